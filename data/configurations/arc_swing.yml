# The handcrafted timing with a swing that advances the foot while lifting it (half-sine arc).
name: arc_swing
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 200, ShiftTime: 1400,
                  TouchdownTime: 200, PhaseShift: 0.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.25, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.42}
  swing: {LiftFirst: 0}
