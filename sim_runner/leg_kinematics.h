// The hexapod's leg geometry and the inverse and forward kinematics of one coxa-femur-tibia
// leg. Legs are numbered L1 L2 L3 (front, middle, rear left) then R1 R2 R3. Angles in radians:
// coxa positive counter-clockwise about the body's z axis from the mounting direction, femur
// positive raising the femur, tibia positive raising the tibia relative to the femur (a knee-up
// stance has tibia < 0). Positions are metres in the body frame (x forward, y left, z up) and
// name the centre of the foot sphere. Plain values, thread-compatible.
#pragma once

#include <Eigen/Core>
#include <array>

namespace bblib::sim {

inline constexpr int kLegs = 6;
inline constexpr int kJointsPerLeg = 3;

struct LegGeometry {
  // Body box and masses (SpaceClimber scale: about 20 kg in all).
  double body_length = 0.5, body_width = 0.3, body_thickness = 0.1;
  double body_mass = 11.0;
  double coxa_length = 0.08, femur_length = 0.25, tibia_length = 0.30;
  double coxa_radius = 0.03, femur_radius = 0.03, tibia_radius = 0.025;
  double foot_radius = 0.03;
  double coxa_mass = 0.3, femur_mass = 0.6, tibia_mass = 0.6;

  // Hip (coxa joint) position in the body frame and the leg's mounting direction (rad).
  Eigen::Vector3d Hip(int leg) const;
  double MountAngle(int leg) const;
  bool IsLeft(int leg) const { return leg < 3; }
  double TotalMass() const { return body_mass + kLegs * (coxa_mass + femur_mass + tibia_mass); }
};

using LegAngles = std::array<double, kJointsPerLeg>;  // coxa, femur, tibia

// Foot centre in the body frame for the given joint angles.
Eigen::Vector3d LegForward(const LegGeometry& geometry, int leg, const LegAngles& q);

// Joint angles that put the foot centre at `foot` (body frame), knee up. A target beyond reach
// is pulled onto the boundary of the workspace; returns false in that case (the angles are
// still the closest reachable pose).
bool LegInverse(const LegGeometry& geometry, int leg, const Eigen::Vector3d& foot, LegAngles* q);

}  // namespace bblib::sim
