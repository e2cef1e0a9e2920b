# The indoor course, after the paper's indoor track: thresholds, a corridor with narrow
# turns between walls, a ramp, stairs, cable bumps and a cluttered room.
name: indoor
description: thresholds, narrow corridor turns, ramp, stairs, cables, clutter
friction: 0.7
bounds: {x: [-2, 16], y: [-3, 9]}
path: [[0, 0], [5.6, 0], [6.1, 0.5], [6.1, 4.0], [7.3, 5.2], [14, 5.2]]
elements:
  # door thresholds
  - {type: step, at: [1.2, 0], length: 0.12, width: 2, height: 0.05}
  - {type: step, at: [2.6, 0], length: 0.12, width: 2, height: 0.05}
  # cable bumps
  - {type: box, at: [3.6, 0], length: 0.05, width: 2, height: 0.03}
  - {type: box, at: [4.2, 0], length: 0.05, width: 2, height: 0.03}
  # corridor walls around the first turn (1.6 m wide, 1.8 m after the turn)
  - {type: wall, at: [4.0, -0.8], length: 2.9, width: 0.1}
  - {type: wall, at: [4.0, 0.9], length: 1.3, width: 0.1}
  - {type: wall, at: [6.9, -0.8], heading: 90, length: 4.7, width: 0.1}
  - {type: wall, at: [5.3, 0.9], heading: 90, length: 3.3, width: 0.1}
  # a 12 deg ramp up in the corridor and a landing
  - {type: ramp, at: [6.2, 1.8], heading: 90, length: 1.0, width: 1.5, rise: 0.21}
  - {type: step, at: [6.2, 2.8], heading: 90, length: 3.0, width: 1.5, height: 0.21}
  # stairs down from the landing, after the second turn
  - {type: step, at: [6.85, 4.45], length: 0.35, width: 1.5, height: 0.14}
  - {type: step, at: [7.2, 4.45], length: 0.35, width: 1.5, height: 0.07}
  # a cluttered room
  - {type: obstacle_field, at: [9.0, 5.2], length: 4.0, width: 2.5, density: 2.0,
     min_height: 0.03, max_height: 0.12, min_size: 0.1, max_size: 0.3, seed: 21}
