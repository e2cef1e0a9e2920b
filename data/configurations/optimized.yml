# A faster tripod tuned in this simulator by hand (the paper's optimized pattern is not
# tabulated): shorter swing, 120 mm/s, a slightly wider and lower stance.
name: optimized
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 120, LengthFactor: 0.55, LiftTime: 150, ShiftTime: 900,
                  TouchdownTime: 150, PhaseShift: 0.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.24, BodyShiftX: 0.0, BodyLean: 0, LegWidth: 0.45}
  swing: {LiftFirst: 1}
