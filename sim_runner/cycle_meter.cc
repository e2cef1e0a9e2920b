#include "sim_runner/cycle_meter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim_runner/stability.h"

namespace bblib::sim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMaxEpd = 10.0;  // Wh/m reported for a cycle that barely moves
constexpr const char* kPerfNames[kPerfCount] = {
    "velocity_x", "velocity_y", "turn_rate", "body_height", "body_width",
    "ssm",        "dsa",        "epd",       "power",       "body_vibration"};
constexpr const char* kStateNames[kStateCount] = {"step_hazard", "slope_x", "slope_y",
                                                  "roughness"};

}  // namespace

const char* PerfName(int feature) { return kPerfNames[feature]; }
const char* StateName(int feature) { return kStateNames[feature]; }

void CycleMeter::Begin(const Hexapod& robot, double time) {
  start_time_ = last_sample_ = time;
  last_position_ = robot.BodyPosition();
  last_velocity_ = robot.BodyLinearVelocity();
  last_yaw_ = robot.Yaw();
  start_position_ = last_position_;
  start_yaw_ = last_yaw_;
  energy_ = window_energy_ = window_time_ = 0;
  perf_ = {};
  state_ = {};
}

void CycleMeter::Step(const Hexapod& robot, double power, double dt, double time) {
  energy_ += power * dt;
  window_energy_ += power * dt;
  window_time_ += dt;
  if (time - last_sample_ >= sample_period_ - 1e-9) Sample(robot, time);
}

void CycleMeter::Sample(const Hexapod& robot, double time) {
  const double dt = time - last_sample_;
  const Eigen::Vector3d position = robot.BodyPosition();
  const double yaw = robot.Yaw();
  const double dyaw = std::remainder(yaw - last_yaw_, 2 * std::numbers::pi);
  // Velocities in the heading frame at the window's middle: R_z(-yaw) (p - p_last) / dt.
  const double mid = last_yaw_ + dyaw / 2;
  const Eigen::Vector3d d = position - last_position_;
  const double vx = (std::cos(mid) * d.x() + std::sin(mid) * d.y()) / dt;
  const double vy = (-std::sin(mid) * d.x() + std::cos(mid) * d.y()) / dt;
  const double w = dyaw / dt;
  perf_[kVelocityX].Add(vx * 1000);
  perf_[kVelocityY].Add(vy * 1000);
  perf_[kTurnRate].Add(w * kRadToDeg);
  // Feet in the body frame; soles are a foot radius below the sphere centres.
  const Eigen::Matrix3d r = robot.BodyRotation();
  const double foot_r = robot.geometry().foot_radius;
  std::vector<Eigen::Vector3d> support;
  Eigen::Vector3d feet[kLegs];
  double height = 0, height_all = 0;
  int stance = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d world = robot.FootPosition(leg);
    feet[leg] = r.transpose() * (world - position);
    height_all += -feet[leg].z() + foot_r;
    if (robot.FootContact(leg)) {
      height += -feet[leg].z() + foot_r;
      ++stance;
      support.push_back(world - Eigen::Vector3d(0, 0, foot_r));
    }
  }
  perf_[kBodyHeight].Add(1000 * (stance > 0 ? height / stance : height_all / kLegs));
  double width = 0;
  for (int l = 0; l < 3; ++l)
    for (int rr = 3; rr < kLegs; ++rr) width = std::max(width, feet[l].y() - feet[rr].y());
  perf_[kBodyWidth].Add(1000 * width);
  // Stability over the convex hull of the feet on the ground.
  const std::vector<int> hull = ConvexHull2D(support);
  std::vector<Eigen::Vector3d> polygon;
  for (int i : hull) polygon.push_back(support[i]);
  const Eigen::Vector3d com = robot.CenterOfMass();
  const Eigen::Vector3d velocity = robot.BodyLinearVelocity();
  const Eigen::Vector3d accel = (velocity - last_velocity_) / dt;
  const Eigen::Vector3d force = robot.Mass() * (Eigen::Vector3d(0, 0, -9.81) - accel);
  perf_[kSsm].Add(1000 * StaticStabilityMargin(polygon, com));
  perf_[kDsa].Add(ForceAngleMargin(polygon, com, force));
  perf_[kPower].Add(window_time_ > 0 ? window_energy_ / window_time_ : 0);
  // Body vibration: |roll rate| + |pitch rate| in the body frame.
  const Eigen::Vector3d omega = r.transpose() * robot.BodyAngularVelocity();
  perf_[kBodyVibration].Add((std::abs(omega.x()) + std::abs(omega.y())) * kRadToDeg);
  last_sample_ = time;
  last_position_ = position;
  last_velocity_ = velocity;
  last_yaw_ = yaw;
  window_energy_ = window_time_ = 0;
}

void CycleMeter::AddState(const TerrainFeatures& f) {
  state_[kStepHazard].Add(f.step_hazard);
  state_[kSlopeX].Add(f.slope_x);
  state_[kSlopeY].Add(f.slope_y);
  state_[kRoughness].Add(f.roughness);
}

CycleResult CycleMeter::End(const Hexapod& robot, const GaitGenerator& gait, double time) const {
  CycleResult out;
  out.duration = time - start_time_;
  // epd distance (paper section II-B): the mean distance the footholds' body-fixed points
  // moved over the cycle, |p_k(end) - p_k(start)| with p_k = x + R_z(yaw) n_k, so that turning
  // on the spot counts as motion and the body's wobble does not.
  const Eigen::Vector3d end = robot.BodyPosition();
  const double yaw = robot.Yaw();
  double travel = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d n = gait.Neutral(leg);
    auto at = [&n](const Eigen::Vector3d& x, double a) {
      return Eigen::Vector2d(x.x() + std::cos(a) * n.x() - std::sin(a) * n.y(),
                             x.y() + std::sin(a) * n.x() + std::cos(a) * n.y());
    };
    travel += (at(end, yaw) - at(start_position_, start_yaw_)).norm();
  }
  const double travel_ = travel / kLegs;
  out.travel = travel_;
  for (int i = 0; i < kStateCount; ++i) out.state[i] = state_[i].mean;
  for (int i = 0; i < kPerfCount; ++i) {
    out.mean[i] = perf_[i].mean;
    out.std[i] = perf_[i].Std();
  }
  // epd = E / d in Wh/m; its cycle std by propagating the power's std at the mean speed.
  const double wh = energy_ / 3600.0;
  const double speed = out.duration > 0 ? travel_ / out.duration : 0;
  out.mean[kEpd] = travel_ > 1e-3 ? std::min(wh / travel_, kMaxEpd) : kMaxEpd;
  out.std[kEpd] = speed > 1e-4 ? std::min(perf_[kPower].Std() / 3600.0 / speed, kMaxEpd) : 0;
  return out;
}

}  // namespace bblib::sim
