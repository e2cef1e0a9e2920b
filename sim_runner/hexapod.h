// The simulated hexapod in ODE: a box body and six legs of capsule segments (coxa, femur,
// tibia) with a round foot, hinge joints driven by compliant position servos. A servo is ODE's
// hinge velocity motor with dParamVel = kp (q_des - q) + qdot_des, limited to max_speed and
// max_torque, and made compliant by the motor row's CFM: torque ~ (kp/cfm)(q_des - q) up to the
// limit, so torques (and the power computed from them) do not depend on the solver's iterations
// the way an infinitely stiff motor's do (docs/simulation.md).
// Ownership: the bodies and joints belong to the ODE world passed in (destroyed with it); the
// robot's collision space and geoms belong to this object, which must be destroyed before the
// world. Thread-compatible (one world per thread).
#pragma once

#include <ode/ode.h>

#include <Eigen/Core>
#include <array>

#include "sim_runner/gait_generator.h"
#include "sim_runner/leg_kinematics.h"
#include "sim_runner/ode_handles.h"

namespace bblib::sim {

struct ServoSettings {
  double kp = 20;           // 1/s; kp * dt <= 0.1 keeps the velocity motor from chattering
  double cfm = 0.05;        // motor-row CFM: stiffness kp / cfm = 400 Nm/rad
  double max_torque = 40;   // Nm
  double max_speed = 4;     // rad/s
};

// What a geom is, for the contact callback (stored as the geom's data pointer).
struct GeomTag {
  enum class Kind { kTerrain, kBody, kFemur, kTibia, kFoot, kCoxa };
  Kind kind = Kind::kTerrain;
  int leg = -1;
};

class Hexapod {
 public:
  static constexpr int kJoints = kLegs * kJointsPerLeg;

  // Builds the robot with its body centre at `position` and heading `yaw` (rad), its legs in
  // the pose `q`. Legs are created straight (where the hinges read 0) and then moved.
  Hexapod(dWorldID world, const LegGeometry& geometry, const ServoSettings& servo,
          const Eigen::Vector3d& position, double yaw, const JointTargets& q);
  Hexapod(const Hexapod&) = delete;
  Hexapod& operator=(const Hexapod&) = delete;

  // Sets every servo's velocity command from targets and target rates.
  void ApplyTargets(const JointTargets& q, const JointTargets& qdot);

  // Joint j = leg * 3 + {0 coxa, 1 femur, 2 tibia}.
  double JointAngle(int j) const;
  double JointRate(int j) const;
  // Torque of the last step about the joint axis on the child segment (from dJointFeedback,
  // moved from the child's centre of mass to the anchor).
  double JointTorque(int j) const;

  Eigen::Vector3d BodyPosition() const;
  Eigen::Matrix3d BodyRotation() const;  // body frame -> world
  Eigen::Vector3d BodyLinearVelocity() const;
  Eigen::Vector3d BodyAngularVelocity() const;  // world frame
  Eigen::Vector3d FootPosition(int leg) const;  // foot sphere centre, world frame
  Eigen::Vector3d CenterOfMass() const;
  double Mass() const { return mass_; }
  double Yaw() const;

  dSpaceID space() const { return space_.get(); }
  const LegGeometry& geometry() const { return geometry_; }

  // Contact flags, reset before and set during each collision pass.
  void ClearContacts();
  void MarkContact(const GeomTag& tag);
  bool FootContact(int leg) const { return foot_contact_[leg]; }
  bool BodyContact() const { return body_contact_; }
  int FeetInContact() const;

 private:
  dBodyID MakeSegment(double mass, double radius, double length, GeomTag::Kind kind, int leg,
                      bool with_geom);

  LegGeometry geometry_;
  ServoSettings servo_;
  dWorldID world_;
  SpacePtr space_;
  dBodyID body_ = nullptr;
  std::array<dBodyID, kJoints> segments_{};
  std::array<dJointID, kJoints> joints_{};
  std::array<dJointFeedback, kJoints> feedback_{};
  std::array<dGeomID, kLegs> feet_{};
  std::array<GeomTag, 4 * kLegs + 1> tags_{};
  std::array<bool, kLegs> foot_contact_{};
  bool body_contact_ = false;
  double mass_ = 0;
};

}  // namespace bblib::sim
