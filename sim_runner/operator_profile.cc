#include "sim_runner/operator_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/behavior.h"
#include "core/sha256.h"

namespace bblib::sim {
namespace {

double Round(double v, double step, double lo, double hi) {
  return std::clamp(std::round(v / step) * step, lo, hi);
}

}  // namespace

GaitParams QuantizeParams(const GaitParams& p) {
  GaitParams q = p;
  q.speed_x_mm_s = Round(p.speed_x_mm_s, 10, 10, 200);
  q.length_factor = Round(p.length_factor, 0.05, 0, 1);
  q.lift_time_ms = Round(p.lift_time_ms, 50, 50, 2000);
  q.shift_time_ms = Round(p.shift_time_ms, 50, 200, 4000);
  q.touchdown_time_ms = Round(p.touchdown_time_ms, 50, 50, 2000);
  q.phase_shift = Round(p.phase_shift, 0.25, 0, 1);
  q.swing_amplitude_mm = Round(p.swing_amplitude_mm, 10, 20, 200);
  q.body_height_m = Round(p.body_height_m, 0.01, 0.10, 0.40);
  q.body_shift_x_m = Round(p.body_shift_x_m, 0.01, -0.15, 0.15);
  q.body_lean_deg = Round(p.body_lean_deg, 1, -20, 20);
  q.leg_width_m = Round(p.leg_width_m, 0.01, 0.25, 0.60);
  return q;
}

Result<std::unique_ptr<OperatorProfile>> OperatorProfile::Create(const std::string& id,
                                                                 const std::string& source,
                                                                 std::uint64_t seed) {
  for (int n = 1; n <= 5; ++n)
    if (id == "op" + std::to_string(n))
      return std::unique_ptr<OperatorProfile>(new OperatorProfile(n, source, seed));
  return InvalidArgument("unknown operator '" + id + "' (op1..op5)", "/operator");
}

OperatorProfile::OperatorProfile(int number, std::string source, std::uint64_t seed)
    : number_(number), source_(std::move(source)), rng_(seed * 7919 + number) {
  const char* styles[] = {"", "cautious", "fast", "explorer", "tuner", "never turns in place"};
  style_ = styles[number];
  if (number == 1) follower_.max_speed_mm_s = 80;
  if (number == 2) follower_.turn_gain = 1.0;
  if (number == 5) follower_.turn_in_place = false;
}

double OperatorProfile::Uniform(double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng_() >> 11) * 0x1.0p-53);
}

GaitParams OperatorProfile::Propose(const CycleContext& c) {
  const double hazard = c.ahead.step_hazard;
  const double slope = std::max(std::abs(c.ahead.slope_x), std::abs(c.ahead.slope_y));
  const bool step = std::abs(hazard) >= 0.05, rough = c.ahead.roughness > 0.2;
  GaitParams p;  // the handcrafted pattern
  switch (number_) {
    case 1:  // cautious
      p.speed_x_mm_s = step || rough ? 40 : 60;
      p.swing_amplitude_mm = step ? 150 : 110;
      p.lift_time_ms = p.touchdown_time_ms = step ? 300 : 200;
      p.phase_shift = slope > 8 ? 1.0 : 0.0;
      p.body_height_m = slope > 8 ? 0.22 : 0.26;
      p.body_lean_deg = hazard > 0.05 ? 5 : hazard < -0.05 ? -5 : 0;
      hold_ = 3;
      break;
    case 2:  // fast
      p.speed_x_mm_s = 140;
      p.shift_time_ms = 800;
      p.lift_time_ms = p.touchdown_time_ms = 100;
      p.swing_amplitude_mm = hazard > 0.09 ? 120 : 70;
      p.body_height_m = 0.2;
      p.leg_width_m = 0.45;
      hold_ = 2;
      break;
    case 3:  // explorer
      p.speed_x_mm_s = Uniform(30, 160);
      p.length_factor = Uniform(0.4, 0.6);
      p.lift_time_ms = Uniform(100, 400);
      p.shift_time_ms = Uniform(700, 1800);
      p.touchdown_time_ms = Uniform(100, 400);
      p.phase_shift = Uniform(0, 1);
      p.swing_amplitude_mm = step ? Uniform(110, 170) : Uniform(50, 160);
      p.body_height_m = Uniform(0.18, 0.32);
      p.body_shift_x_m = Uniform(-0.05, 0.05);
      p.body_lean_deg = Uniform(-8, 8);
      p.leg_width_m = Uniform(0.36, 0.5);
      hold_ = 2 + static_cast<int>(rng_() % 3);
      break;
    case 4: {  // tuner: one parameter nudged each cycle from the current setting
      p = started_ ? current_ : p;
      switch (rng_() % 5) {
        case 0: p.speed_x_mm_s += Uniform(-20, 20); break;
        case 1: p.swing_amplitude_mm += Uniform(-20, 20); break;
        case 2: p.body_height_m += Uniform(-0.02, 0.02); break;
        case 3: p.shift_time_ms += Uniform(-200, 200); break;
        default: p.leg_width_m += Uniform(-0.02, 0.02); break;
      }
      if (step) p.swing_amplitude_mm = std::max(p.swing_amplitude_mm, 130.0);
      p.speed_x_mm_s = std::clamp(p.speed_x_mm_s, 30.0, 150.0);
      hold_ = 1;
      break;
    }
    default:  // steady, never turns in place
      p.speed_x_mm_s = step ? 50 : slope > 8 ? 60 : 90;
      p.swing_amplitude_mm = step ? 140 : 100;
      p.shift_time_ms = 1200;
      p.phase_shift = slope > 8 ? 0.5 : 0.0;
      p.leg_width_m = slope > 8 ? 0.46 : 0.42;
      hold_ = 2;
      break;
  }
  return QuantizeParams(p);
}

Decision OperatorProfile::Named(GaitParams params) {
  const std::string key = ParametersCanonicalJson(GaitParamsToParameters(params));
  // Named by content (the first 8 hex digits of the parameters' SHA-256), so one name always
  // means one parametrization, across runs, seeds and invocations.
  auto [it, inserted] = names_.emplace(key, "");
  if (inserted) it->second = source_ + "-" + Sha256Hex(key).substr(0, 8);
  return {it->second, params};
}

Decision OperatorProfile::Choose(const CycleContext& context) {
  // Hold the current choice for its cycles, unless a step appears ahead (op1, op5 react).
  const bool alarm = std::abs(context.ahead.step_hazard) >= 0.05 &&
                     (number_ == 1 || number_ == 5) &&
                     current_.swing_amplitude_mm < 130;
  if (started_ && hold_ > 1 && !alarm) {
    --hold_;
    return Named(current_);
  }
  current_ = Propose(context);
  started_ = true;
  return Named(current_);
}

}  // namespace bblib::sim
