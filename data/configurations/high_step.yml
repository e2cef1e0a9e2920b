# For steps: a lift-first swing of 140 mm, slow and high.
name: high_step
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 300, ShiftTime: 1400,
                  TouchdownTime: 300, PhaseShift: 0.0, SwingAmplitude: 140}
  posture: {BodyHeight: 0.27, BodyShiftX: 0, BodyLean: 5, LegWidth: 0.42}
  swing: {LiftFirst: 1}
