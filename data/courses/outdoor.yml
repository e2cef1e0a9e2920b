# The outdoor course, after the paper's outdoor track: a chain of obstacles that ask for
# different adaptations (rubble, a hill with a descent, a step up and down, a side slope,
# stairs up and down, a steep hill with a turn on top, a boulder field), along a path with a
# left turn.
name: outdoor
description: rubble, hill, step, side slope, stairs, steep hill with turn, boulders
friction: 0.8
bounds: {x: [-2, 24], y: [-4, 12]}
path: [[0, 0], [17.5, 0], [18.5, 1], [18.5, 10]]
elements:
  # 1: low rubble
  - {type: obstacle_field, at: [1.2, 0], length: 2.0, width: 2.5, density: 3, min_height: 0.02,
     max_height: 0.06, min_size: 0.1, max_size: 0.25, seed: 11}
  # 2: a gentle hill (10 deg up, plateau, 12 deg down)
  - {type: hill, at: [4.0, 0], up: 1.4, top: 0.8, down: 1.2, height: 0.25, width: 3}
  # 3: a 10 cm platform: step up, then step down
  - {type: step, at: [8.0, 0], length: 1.6, width: 3, height: 0.10}
  # 4: side slope of 12 deg across the path
  - {type: slope, at: [10.4, 0], length: 1.8, width: 2.6, angle_y: 12, base: 0}
  # 5: stairs up and down, 6 cm risers
  - {type: stairs, at: [13.0, 0], count: 3, rise: 0.06, run: 0.4, top_length: 0.6, down: true}
  # 6: a steep hill (18 deg) with the turn on its top
  - {type: ramp, at: [15.6, 0], length: 1.2, width: 3, rise: 0.39}
  - {type: box, at: [16.8, 0], length: 3.2, width: 3.5, height: 0.39}
  - {type: ramp, at: [18.5, 1.6], heading: 90, length: 1.2, width: 3.4, rise: -0.39, base: 0.39}
  # 7: boulder field after the turn
  - {type: obstacle_field, at: [18.5, 4.2], heading: 90, length: 3.5, width: 2.5, density: 1.5,
     min_height: 0.04, max_height: 0.16, min_size: 0.15, max_size: 0.35, seed: 12}
