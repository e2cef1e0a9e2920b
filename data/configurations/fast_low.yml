# Fast and low: 150 mm/s, a low body and a short swing; efficient on flat ground, poor on steps.
name: fast_low
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 150, LengthFactor: 0.5, LiftTime: 100, ShiftTime: 800,
                  TouchdownTime: 100, PhaseShift: 0.0, SwingAmplitude: 60}
  posture: {BodyHeight: 0.18, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.45}
  swing: {LiftFirst: 1}
