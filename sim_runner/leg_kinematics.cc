#include "sim_runner/leg_kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bblib::sim {

Eigen::Vector3d LegGeometry::Hip(int leg) const {
  // Front and rear legs sit at the body's corners, the middle legs at its sides.
  const int row = leg % 3;  // 0 front, 1 middle, 2 rear
  const double x = row == 0 ? body_length / 2 : row == 1 ? 0.0 : -body_length / 2;
  const double y = IsLeft(leg) ? body_width / 2 : -body_width / 2;
  return {x, y, 0.0};
}

double LegGeometry::MountAngle(int leg) const {
  // 45 deg forward-out for front legs, straight out for the middle, 45 deg back-out for rear.
  constexpr double kPi = std::numbers::pi;
  const int row = leg % 3;
  const double left = row == 0 ? kPi / 4 : row == 1 ? kPi / 2 : 3 * kPi / 4;
  return IsLeft(leg) ? left : -left;
}

Eigen::Vector3d LegForward(const LegGeometry& g, int leg, const LegAngles& q) {
  // Planar two-link chain in the leg plane after the coxa yaw:
  // r = Lc + Lf cos(q2) + Lt cos(q2 + q3), z = Lf sin(q2) + Lt sin(q2 + q3).
  const double yaw = g.MountAngle(leg) + q[0];
  const double r = g.coxa_length + g.femur_length * std::cos(q[1]) +
                   g.tibia_length * std::cos(q[1] + q[2]);
  const double z = g.femur_length * std::sin(q[1]) + g.tibia_length * std::sin(q[1] + q[2]);
  return g.Hip(leg) + Eigen::Vector3d(r * std::cos(yaw), r * std::sin(yaw), z);
}

bool LegInverse(const LegGeometry& g, int leg, const Eigen::Vector3d& foot, LegAngles* q) {
  const Eigen::Vector3d d = foot - g.Hip(leg);
  // Coxa: the leg plane points at the foot; angle relative to the mount, wrapped to (-pi, pi].
  double q1 = std::atan2(d.y(), d.x()) - g.MountAngle(leg);
  q1 = std::remainder(q1, 2 * std::numbers::pi);
  // Femur and tibia: law of cosines in the leg plane (u outward from the femur joint, w up).
  const double u = std::hypot(d.x(), d.y()) - g.coxa_length;
  const double w = d.z();
  const double l2 = g.femur_length, l3 = g.tibia_length;
  double dist = std::hypot(u, w);
  const double max_reach = l2 + l3 - 1e-6, min_reach = std::abs(l2 - l3) + 1e-6;
  const bool reachable = dist <= max_reach && dist >= min_reach;
  dist = std::clamp(dist, min_reach, max_reach);
  const double cos_knee = std::clamp((dist * dist - l2 * l2 - l3 * l3) / (2 * l2 * l3), -1.0, 1.0);
  const double q3 = -std::acos(cos_knee);  // knee up: tibia bends down
  const double q2 = std::atan2(w, u) - std::atan2(l3 * std::sin(q3), l2 + l3 * std::cos(q3));
  *q = {q1, q2, q3};
  return reachable;
}

}  // namespace bblib::sim
