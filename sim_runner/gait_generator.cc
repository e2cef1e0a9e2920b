#include "sim_runner/gait_generator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bblib::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kFrontFootX = 0.43;       // neutral x of the front and rear feet (m)
constexpr double kCornerWidthRatio = 0.8;  // corner feet lateral offset / LegWidth
constexpr double kHeightRate = 0.05;       // m/s at which stance feet follow a new BodyHeight

// Tripod offsets (L1 R2 L3 | R1 L2 R3) and wave offsets (L3 L2 L1 R3 R2 R1, one sixth apart).
constexpr double kTripodOffset[kLegs] = {0.0, 0.5, 0.0, 0.5, 0.0, 0.5};
constexpr double kWaveOffset[kLegs] = {2.0 / 6, 1.0 / 6, 0.0, 5.0 / 6, 4.0 / 6, 3.0 / 6};

// Smooth 0..1 ramp with zero end velocities: (1 - cos(pi s)) / 2.
double Ramp(double s) { return 0.5 * (1 - std::cos(std::numbers::pi * std::clamp(s, 0.0, 1.0))); }

double Wrap01(double x) { return x - std::floor(x); }

}  // namespace

GaitGenerator::GaitGenerator(const LegGeometry& geometry, const GaitParams& params)
    : geometry_(geometry), params_(params) {
  for (int leg = 0; leg < kLegs; ++leg) {
    feet_[leg] = Neutral(leg);
    liftoff_[leg] = feet_[leg];
    swinging_[leg] = InSwing(leg);
  }
}

void GaitGenerator::SetParams(const GaitParams& params) { params_ = params; }

double GaitGenerator::SwingFraction() const {
  const double p = params_.phase_shift;
  return (1 - p) * 0.5 + p / 6.0;
}

double GaitGenerator::Period() const { return params_.SwingSeconds() / SwingFraction(); }

double GaitGenerator::PhaseOffset(int leg) const {
  const double p = params_.phase_shift;
  return (1 - p) * kTripodOffset[leg] + p * kWaveOffset[leg];
}

double GaitGenerator::LegPhase(int leg) const { return Wrap01(phase_ - PhaseOffset(leg)); }

Eigen::Vector3d GaitGenerator::Neutral(int leg) const {
  const int row = leg % 3;
  const double side = geometry_.IsLeft(leg) ? 1.0 : -1.0;
  const double x = row == 0 ? kFrontFootX : row == 1 ? 0.0 : -kFrontFootX;
  const double y = row == 1 ? params_.leg_width_m : kCornerWidthRatio * params_.leg_width_m;
  return {x - params_.body_shift_x_m, side * y,
          -params_.body_height_m + geometry_.foot_radius};
}

Eigen::Vector3d GaitGenerator::TouchdownPoint(int leg, const MotionCommand& command) const {
  // Stroke = velocity of the ground under the neutral point (body frame) times stance time:
  // v_foot = -(v + w x p); the foot lands LengthFactor of the stroke ahead of neutral.
  const Eigen::Vector3d n = Neutral(leg);
  const double w = command.turn_deg_s * kDegToRad;
  const Eigen::Vector3d v(command.vx_mm_s / 1000 - w * n.y(), command.vy_mm_s / 1000 + w * n.x(),
                          0);
  const double stance = Period() * DutyFactor();
  return n + params_.length_factor * stance * v;
}

void GaitGenerator::SwingFoot(int leg, double s, const MotionCommand& command) {
  const Eigen::Vector3d p0 = liftoff_[leg];
  const Eigen::Vector3d p1 = TouchdownPoint(leg, command);
  const double z_stance = Neutral(leg).z();
  const double amplitude = params_.swing_amplitude_mm / 1000;
  Eigen::Vector3d p;
  if (params_.lift_first) {
    // Lift straight up, advance at full height, lower straight down (shares of the swing time).
    const double total = params_.SwingSeconds();
    const double a = params_.lift_time_ms / 1000 / total;
    const double b = a + params_.shift_time_ms / 1000 / total;
    const double lift = s < a ? Ramp(s / a) : s < b ? 1.0 : 1.0 - Ramp((s - b) / (1 - b));
    const double advance = s < a ? 0.0 : s < b ? Ramp((s - a) / (b - a)) : 1.0;
    p = p0 + advance * (p1 - p0);
    const double z_from = s < b ? p0.z() : z_stance;
    p.z() = z_from + lift * (z_stance + amplitude - z_from);
  } else {
    // Advance along the whole swing while lifting on a half-sine arc.
    p = p0 + Ramp(s) * (p1 - p0);
    p.z() = p0.z() + Ramp(s) * (z_stance - p0.z()) + amplitude * std::sin(std::numbers::pi * s);
  }
  feet_[leg] = p;
}

bool GaitGenerator::Advance(double dt, const MotionCommand& command) {
  phase_ += dt / Period();
  const bool cycle_ended = phase_ >= 1.0;
  phase_ = Wrap01(phase_);
  const double w = command.turn_deg_s * kDegToRad;
  const Eigen::Vector3d v(command.vx_mm_s / 1000, command.vy_mm_s / 1000, 0);
  for (int leg = 0; leg < kLegs; ++leg) {
    const bool swing = InSwing(leg);
    if (swing && !swinging_[leg]) liftoff_[leg] = feet_[leg];
    swinging_[leg] = swing;
    if (swing) {
      SwingFoot(leg, LegPhase(leg) / SwingFraction(), command);
      continue;
    }
    // Stance: the foot moves against the body twist, dp = -(v + w x p) dt.
    Eigen::Vector3d& p = feet_[leg];
    p.x() -= (v.x() - w * p.y()) * dt;
    p.y() -= (v.y() + w * p.x()) * dt;
    const double z_target = Neutral(leg).z();
    p.z() += std::clamp(z_target - p.z(), -kHeightRate * dt, kHeightRate * dt);
  }
  return cycle_ended;
}

FootArray GaitGenerator::FeetBody() const {
  // Body pitched nose up by BodyLean: R_b = R_y(-lean); p_body = R_b^T p_level.
  const Eigen::Matrix3d rt =
      Eigen::AngleAxisd(-params_.body_lean_deg * kDegToRad, Eigen::Vector3d::UnitY())
          .toRotationMatrix()
          .transpose();
  FootArray out;
  for (int leg = 0; leg < kLegs; ++leg) out[leg] = rt * feet_[leg];
  return out;
}

JointTargets GaitGenerator::Targets() const {
  const FootArray feet = FeetBody();
  JointTargets q;
  for (int leg = 0; leg < kLegs; ++leg) LegInverse(geometry_, leg, feet[leg], &q[leg]);
  return q;
}

}  // namespace bblib::sim
