# The example of the paper "Towards Lifelong Learning of Optimal Control for Kinematically
# Complex Robots" (Fig. 4), as quoted in SPEC section 2: a parameter behavior and a configuration
# evaluation. planar_rigid_pattern3 is not printed in the paper; its values here are
# illustrative, so that the configuration can be imported. The two referenced files,
# topology_0.yml and planar_rigid_noSlope.yml, lie next to this file.
name: planar_pattern
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.51, LiftTime: 200, ShiftTime: 1400,
                  TouchdownTime: 200, PhaseShift: 0.0}
  posture: {BodyHeight: 0.26, BodyShiftX: 0.1, BodyLean: 10.0, LegWidth: 0.42}
---
# Illustrative (not in the paper).
name: planar_rigid_pattern3
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 45, LengthFactor: 0.5, LiftTime: 250, ShiftTime: 1500,
                  TouchdownTime: 250, PhaseShift: 0.0}
  posture: {BodyHeight: 0.25, BodyShiftX: 0.0, BodyLean: 0.0, LegWidth: 0.45}
---
name: planar_rigid_test3
topology: topology_0.yml
merge type: wta
behaviors:
  planar_rigid_pattern3: 1
context evaluations:
  - setup: real
    evaluations: 53
    state: planar_rigid_noSlope.yml
    performance:
      velocity x: [45, 3, mm/s]          # [mean, std over evaluations, unit]
      velocity y: [5, 1, mm/s]
      turn rate: [0, 0, °/s]
      body height: [250, 0, mm]
      body width: [890, 0, mm]
      ssm: [145, 0, mm]
      epd: [0.73, 0.1, Wh/m]
      power consumption: [119, 7, W]
