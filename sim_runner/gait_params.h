// The walking-pattern generator's parameters (SPEC section 3, the paper's table), as a plain
// struct with the handcrafted pattern as defaults, and its conversion from and to a parameter
// behavior's ParameterMap. Plain value, thread-compatible.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/status.h"

namespace bblib::sim {

struct GaitParams {
  // walking_speed.*
  double speed_x_mm_s = 50;         // SpeedX: forward speed the pattern walks at (mm/s)
  double length_factor = 0.5;       // LengthFactor: share of the stroke ahead of the neutral point
  double lift_time_ms = 200;        // LiftTime: swing phase raising the foot
  double shift_time_ms = 1400;      // ShiftTime: swing phase moving the raised foot forward
  double touchdown_time_ms = 200;   // TouchdownTime: swing phase lowering the foot
  double phase_shift = 0.0;         // PhaseShift: 0 tripod ... 1 wave gait
  double swing_amplitude_mm = 100;  // SwingAmplitude: foot lift above the stance height
  // posture.*
  double body_height_m = 0.25;  // BodyHeight: body centre above the ground under the feet
  double body_shift_x_m = 0;    // BodyShiftX: body shifted forward over the foot pattern
  double body_lean_deg = 0;     // BodyLean: body pitch, positive nose up
  double leg_width_m = 0.42;    // LegWidth: lateral distance of the middle feet from the centre
  // swing.LiftFirst (not in the paper's table): 1 raises the foot before it advances, 0 advances
  // while lifting (a half-sine arc over the whole swing).
  bool lift_first = true;

  bool operator==(const GaitParams&) const = default;

  // Swing duration in seconds: lift + shift + touchdown.
  double SwingSeconds() const;
};

// One row of the paper's parameter table: the dotted path, its range and the member it sets.
struct GaitParameterRange {
  const char* path;
  double min;
  double max;
  double GaitParams::*member;
};

// The table's rows in its order (walking_speed.SpeedX first; swing.LiftFirst is not a row).
std::span<const GaitParameterRange> GaitParameterRanges();

// The parameters of a behavior over the defaults: known dotted paths overwrite their default,
// missing ones keep it. A value outside the table's range is an InvalidArgument naming the
// parameter (field "/parameters/walking_speed.SpeedX"); unknown paths are ignored and listed in
// `*ignored` when given.
Result<GaitParams> GaitParamsFromParameters(const ParameterMap& parameters,
                                            std::vector<std::string>* ignored = nullptr);

// Every parameter of the table (and swing.LiftFirst) as a ParameterMap.
ParameterMap GaitParamsToParameters(const GaitParams& params);

}  // namespace bblib::sim
