# More walking patterns for the demo library: the handcrafted and the optimized plane patterns of
# the paper's Table I (parameters as printed there; "all other parameters are kept at their
# default value", here the handcrafted ones of SPEC section 3) and three variants.
# ILLUSTRATIVE NUMBERS: the evaluations below are plausible values made up for the demo (the
# handcrafted/optimized real-robot speeds follow the paper's 1.23 m and 1.38 m in 30 s); they are
# not measurements.
name: handcrafted_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 200, ShiftTime: 1400,
                  TouchdownTime: 200, PhaseShift: 0.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.25, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.42}
---
name: optimized_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 240, ShiftTime: 1560,
                  TouchdownTime: 1600, PhaseShift: 0.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.275, BodyShiftX: 0.1, BodyLean: 0, LegWidth: 0.42}
---
# Illustrative variant: fast, with the body low (tips over on rough ground).
name: fast_low_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 140, LengthFactor: 0.8, LiftTime: 150, ShiftTime: 700,
                  TouchdownTime: 150, PhaseShift: 0.0, SwingAmplitude: 80}
  posture: {BodyHeight: 0.18, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.5}
---
# Illustrative variant: slow, high body and high swing for steps and rough ground.
name: careful_high_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 30, LengthFactor: 0.4, LiftTime: 400, ShiftTime: 2200,
                  TouchdownTime: 400, PhaseShift: 0.0, SwingAmplitude: 160}
  posture: {BodyHeight: 0.32, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.45}
---
# Illustrative variant: leaning into a slope, the body shifted forward.
name: slope_lean_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 40, LengthFactor: 0.45, LiftTime: 250, ShiftTime: 1800,
                  TouchdownTime: 250, PhaseShift: 0.0, SwingAmplitude: 110}
  posture: {BodyHeight: 0.24, BodyShiftX: 0.05, BodyLean: 12, LegWidth: 0.48}
---
name: handcrafted
topology: topology_0.yml
merge type: wta
behaviors:
  handcrafted_pattern: 1
context evaluations:
  - setup: real
    evaluations: 30
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [41, 2.5, mm/s]
      velocity y: [2, 1.5, mm/s]
      turn rate: [0.1, 0.3, deg/s]
      body height: [250, 4, mm]
      body width: [890, 6, mm]
      ssm: [150, 8, mm]
      epd: [0.80, 0.06, Wh/m]
      power consumption: [118, 6, W, 9]
  - setup: sim
    evaluations: 120
    failures: 2
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [47, 2, mm/s]
      velocity y: [1, 1, mm/s]
      turn rate: [0, 0.2, deg/s]
      body height: [249, 2, mm]
      body width: [888, 3, mm]
      ssm: [152, 5, mm]
      dsa: [18, 2, deg]
      epd: [0.80, 0.05, Wh/m]
      power: [135, 5, W, 8]
      body vibration: [4.2, 0.8, deg/s]
  - setup: sim
    evaluations: 64
    failures: 5
    state: {step hazard: 0.0, slope x: 10, slope y: 0, roughness: 0.2}
    performance:
      velocity x: [36, 4, mm/s]
      velocity y: [3, 2, mm/s]
      turn rate: [0.4, 0.5, deg/s]
      body height: [243, 5, mm]
      body width: [885, 5, mm]
      ssm: [118, 10, mm]
      dsa: [12, 3, deg]
      epd: [1.15, 0.12, Wh/m]
      power: [149, 8, W, 11]
      body vibration: [6.5, 1.2, deg/s]
---
name: optimized
topology: topology_0.yml
merge type: wta
behaviors:
  optimized_pattern: 1
context evaluations:
  - setup: real
    evaluations: 30
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [46, 2, mm/s]
      velocity y: [1.5, 1, mm/s]
      turn rate: [0.1, 0.2, deg/s]
      body height: [275, 3, mm]
      body width: [890, 5, mm]
      ssm: [132, 7, mm]
      epd: [0.73, 0.05, Wh/m]
      power consumption: [121, 5, W, 7]
  - setup: sim:cmaes
    evaluations: 200
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [50, 1, mm/s]
      velocity y: [0.5, 0.5, mm/s]
      turn rate: [0, 0.1, deg/s]
      body height: [274, 2, mm]
      body width: [889, 2, mm]
      ssm: [135, 4, mm]
      dsa: [16, 2, deg]
      epd: [0.70, 0.03, Wh/m]
      power: [126, 4, W, 6]
      body vibration: [2.9, 0.5, deg/s]
---
name: fast_low
topology: topology_0.yml
merge type: wta
behaviors:
  fast_low_pattern: 1
context evaluations:
  - setup: sim
    evaluations: 80
    failures: 3
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [132, 6, mm/s]
      velocity y: [4, 3, mm/s]
      turn rate: [0.8, 0.6, deg/s]
      body height: [181, 6, mm]
      body width: [1010, 8, mm]
      ssm: [95, 12, mm]
      dsa: [9, 2, deg]
      epd: [0.52, 0.05, Wh/m]
      power: [196, 10, W, 15]
      body vibration: [11.5, 2.1, deg/s]
  - setup: sim
    evaluations: 10
    failures: 4
    state: {step hazard: 0.1, slope x: 0, slope y: 0, roughness: 0.5}
    performance:
      velocity x: [88, 25, mm/s]
      velocity y: [9, 7, mm/s]
      turn rate: [2.5, 2, deg/s]
      body height: [172, 15, mm]
      body width: [1000, 20, mm]
      ssm: [60, 25, mm]
      dsa: [4, 2, deg]
      epd: [0.95, 0.3, Wh/m]
      power: [210, 25, W, 30]
      body vibration: [24, 6, deg/s]
---
name: careful_high
topology: topology_0.yml
merge type: wta
behaviors:
  careful_high_pattern: 1
context evaluations:
  - setup: sim
    evaluations: 90
    failures: 1
    state: {step hazard: 0.1, slope x: 0, slope y: 0, roughness: 0.5}
    performance:
      velocity x: [27, 3, mm/s]
      velocity y: [2, 1.5, mm/s]
      turn rate: [0.3, 0.4, deg/s]
      body height: [318, 6, mm]
      body width: [905, 6, mm]
      ssm: [160, 9, mm]
      dsa: [22, 3, deg]
      epd: [1.40, 0.15, Wh/m]
      power: [142, 7, W, 10]
      body vibration: [5.1, 1.0, deg/s]
  - setup: real
    evaluations: 12
    state: {step hazard: 0.1, slope x: 0, slope y: 0, roughness: 0.4}
    performance:
      velocity x: [24, 4, mm/s]
      velocity y: [3, 2, mm/s]
      turn rate: [0.5, 0.5, °/s]
      body height: [315, 8, mm]
      body width: [0.905, 0.008, m]
      ssm: [155, 12, mm]
      epd: [1.55, 0.2, Wh/m]
      power consumption: [0.131, 0.009, kW]
---
name: slope_lean
topology: topology_0.yml
merge type: wta
behaviors:
  slope_lean_pattern: 1
context evaluations:
  - setup: sim
    evaluations: 75
    failures: 2
    state: {step hazard: 0.0, slope x: 20, slope y: 0, roughness: 0.2}
    performance:
      velocity x: [33, 3, mm/s]
      velocity y: [2, 2, mm/s]
      turn rate: [0.2, 0.4, deg/s]
      body height: [238, 5, mm]
      body width: [950, 6, mm]
      ssm: [124, 9, mm]
      dsa: [14, 3, deg]
      epd: [1.30, 0.1, Wh/m]
      power: [151, 8, W, 12]
      body vibration: [5.8, 1.1, deg/s]
  - setup: sim
    evaluations: 40
    failures: 1
    state: {step hazard: 0.0, slope x: 10, slope y: 0, roughness: 0.2}
    performance:
      velocity x: [38, 3, mm/s]
      velocity y: [1, 1, mm/s]
      turn rate: [0.1, 0.3, deg/s]
      body height: [240, 4, mm]
      body width: [948, 5, mm]
      ssm: [131, 8, mm]
      dsa: [15, 2, deg]
      epd: [1.05, 0.08, Wh/m]
      power: [141, 7, W, 10]
      body vibration: [5.0, 0.9, deg/s]
