# A wave gait: one leg in the air at a time, five on the ground; slow and stable.
name: wave
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 30, LengthFactor: 0.5, LiftTime: 200, ShiftTime: 600,
                  TouchdownTime: 200, PhaseShift: 1.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.25, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.45}
  swing: {LiftFirst: 1}
