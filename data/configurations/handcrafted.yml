# The handcrafted pattern of the paper's table (SPEC section 3): a tripod at 50 mm/s.
name: handcrafted
type: parameter behavior
parameters:
  walking_speed: {SpeedX: 50, LengthFactor: 0.5, LiftTime: 200, ShiftTime: 1400,
                  TouchdownTime: 200, PhaseShift: 0.0, SwingAmplitude: 100}
  posture: {BodyHeight: 0.25, BodyShiftX: 0, BodyLean: 0, LegWidth: 0.42}
  swing: {LiftFirst: 1}
