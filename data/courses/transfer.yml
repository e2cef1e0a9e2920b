# The transfer course: a 12 cm step 1.5 m from the start (within 2 m, SPEC section 8), a 2 m
# plane on top of it, then a 4 m field of obstacles up to 20 cm on the same level, then plane.
name: transfer
description: 12 cm step at 1.5 m, 2 m plane, obstacle field up to 20 cm
friction: 0.8
bounds: {x: [-2, 11], y: [-3, 3]}
path: [[0, 0], [9.5, 0]]
elements:
  - {type: step, at: [1.5, 0], length: 8.5, width: 4, height: 0.12}
  - {type: obstacle_field, at: [3.5, 0], length: 4, width: 2.4, base: 0.12, density: 1.6,
     min_height: 0.03, max_height: 0.20, min_size: 0.12, max_size: 0.3, seed: 7}
