#include "sim_runner/gait_params.h"

#include <cmath>
#include <string>
#include <vector>

namespace bblib::sim {
namespace {

using Row = GaitParameterRange;

constexpr Row kRows[] = {
    {"walking_speed.SpeedX", 0, 200, &GaitParams::speed_x_mm_s},
    {"walking_speed.LengthFactor", 0, 1, &GaitParams::length_factor},
    {"walking_speed.LiftTime", 50, 2000, &GaitParams::lift_time_ms},
    {"walking_speed.ShiftTime", 200, 4000, &GaitParams::shift_time_ms},
    {"walking_speed.TouchdownTime", 50, 2000, &GaitParams::touchdown_time_ms},
    {"walking_speed.PhaseShift", 0, 1, &GaitParams::phase_shift},
    {"walking_speed.SwingAmplitude", 20, 200, &GaitParams::swing_amplitude_mm},
    {"posture.BodyHeight", 0.10, 0.40, &GaitParams::body_height_m},
    {"posture.BodyShiftX", -0.15, 0.15, &GaitParams::body_shift_x_m},
    {"posture.BodyLean", -20, 20, &GaitParams::body_lean_deg},
    {"posture.LegWidth", 0.25, 0.60, &GaitParams::leg_width_m},
};
constexpr const char* kLiftFirst = "swing.LiftFirst";

}  // namespace

std::span<const GaitParameterRange> GaitParameterRanges() { return kRows; }

double GaitParams::SwingSeconds() const {
  return (lift_time_ms + shift_time_ms + touchdown_time_ms) / 1000.0;
}

Result<GaitParams> GaitParamsFromParameters(const ParameterMap& parameters,
                                            std::vector<std::string>* ignored) {
  GaitParams params;
  for (const auto& [path, value] : parameters) {
    const std::string field = "/parameters/" + path;
    if (!std::isfinite(value))
      return InvalidArgument("parameter " + path + " is not finite", field);
    bool known = false;
    for (const Row& row : kRows) {
      if (path != row.path) continue;
      known = true;
      if (value < row.min || value > row.max) {
        return InvalidArgument("parameter " + path + " = " + std::to_string(value) +
                                   " is outside [" + std::to_string(row.min) + ", " +
                                   std::to_string(row.max) + "]",
                               field);
      }
      params.*row.member = value;
    }
    if (path == kLiftFirst) {
      known = true;
      if (value != 0 && value != 1) return InvalidArgument(path + " must be 0 or 1", field);
      params.lift_first = value == 1;
    }
    if (!known && ignored != nullptr) ignored->push_back(path);
  }
  return params;
}

ParameterMap GaitParamsToParameters(const GaitParams& params) {
  ParameterMap map;
  for (const Row& row : kRows) map[row.path] = params.*row.member;
  map[kLiftFirst] = params.lift_first ? 1 : 0;
  return map;
}

}  // namespace bblib::sim
