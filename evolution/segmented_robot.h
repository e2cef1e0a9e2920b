// The segmented robot of Auerbach & Bongard (GECCO 2009, section 2.1) in ODE, with its task
// scene: a ground plane and a rectangular target box to approach, grasp and lift.
//
// Body: three equal box segments in a row along +x (front segment at +x), joined by hinges about
// the lateral axis that fold the outer segments upward from 0 to 90 deg (front joint: the front
// segment's front end up; rear joint: the rear end up). Two legs at the anterior edge of each
// segment, one per side, on universal joints: sagittal (about the lateral axis) and coronal
// (about the longitudinal axis), both +-45 deg; 0/0 keeps the leg perpendicular to its segment;
// a positive coronal angle abducts the leg (mirrored left/right). Each leg ends in a spherical
// foot. 14 motors: position servos (ODE velocity motors, dParamVel = kp (target - angle)).
// Sensors: touch in every foot, distance D = 1 - sqrt(d / 5 m) of a point to the target's
// surface (0 beyond 5 m, 0.91 for a foot touching) in every foot and on the back (top of the middle
// segment), joint angles normalized to [-1, 1] (legs) or [0, 1] (body joints).
// Ownership: owns its ODE world, space, geoms. Thread-compatible: one per thread, with an
// OdeThreadScope alive (sim_runner/ode_handles.h); Step serializes the quickstep with the other
// worlds of the process for ODE's global random seed (so runs are repeatable).
#pragma once

#include <ode/ode.h>

#include <array>
#include <vector>

namespace bblib::evolution {

// Legs: 0 front-left, 1 front-right, 2 middle-left, 3 middle-right, 4 rear-left, 5 rear-right.
inline constexpr int kLegs = 6;
inline constexpr int kMotors = 14;  // 12 leg DOF (leg*2 + {0 sagittal, 1 coronal}), 2 body joints

struct RobotDimensions {
  double segment_length = 0.4, segment_width = 0.3, segment_height = 0.08;  // m
  double segment_mass = 1.0;                                                // kg
  double leg_length = 0.25, leg_radius = 0.025, leg_mass = 0.2;             // hip to foot centre
  double foot_radius = 0.04;
  double target_size = 0.2;    // cube edge, m
  double target_mass = 0.1;    // kg
  double friction = 1.0;
  double leg_torque = 10, body_torque = 20;  // Nm
  double kp = 10;              // 1/s (kp * dt <= 0.1)
  double max_speed = 4;        // rad/s
};

struct SceneOptions {
  double target_distance = 0;  // m from the flat robot's front face to the target's near face
  bool front_raised = false;   // regime 1: the front segment starts folded up 90 deg
  double step = 0.01;          // s per time step
};

struct SensorReading {
  std::array<bool, kLegs> touch{};        // foot touches anything
  std::array<double, kLegs> distance{};   // foot distance sensor
  double back_distance = 0;
  std::array<double, kMotors> angle{};    // normalized joint angles
  bool body_touches_target = false;
};

class SegmentedWorld {
 public:
  SegmentedWorld(const RobotDimensions& dims, const SceneOptions& scene);
  ~SegmentedWorld();
  SegmentedWorld(const SegmentedWorld&) = delete;
  SegmentedWorld& operator=(const SegmentedWorld&) = delete;

  // Sets the servo targets from motor commands in [0, 1] (motor m maps to its joint range) and
  // advances one time step. Sensors reflect the state after the step.
  void Step(const std::array<double, kMotors>& commands);
  SensorReading Sense() const;

  // Height of the target's lowest point above the ground (0 resting), m.
  double TargetHeight() const;
  // Largest linear speed of any robot body, m/s.
  double MaxRobotSpeed() const;
  double JointAngle(int motor) const;  // rad

  // Staging for tests: moves a foot's centre (its leg follows rigidly) or the target.
  void PlaceFoot(int leg, double x, double y, double z);
  void PlaceTarget(double x, double y, double z);
  // Runs only the collision pass (sets the touch flags) without stepping.
  void Collide();

  dBodyID target() const { return target_; }
  double time() const { return time_; }

 private:
  static void NearCallback(void* data, dGeomID a, dGeomID b);
  double DistanceToTarget(const dReal* point) const;

  RobotDimensions dims_;
  SceneOptions scene_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;  // everything; robot-robot pairs are skipped
  dJointGroupID contacts_ = nullptr;
  dGeomID ground_ = nullptr;
  dGeomID target_geom_ = nullptr;
  dBodyID target_ = nullptr;
  std::array<dBodyID, 3> segments_{};
  std::array<dBodyID, kLegs> legs_{};
  std::array<dGeomID, kLegs> feet_{};
  std::array<dJointID, kLegs> hips_{};
  std::array<dJointID, 2> body_joints_{};  // 0 front, 1 rear
  std::array<bool, kLegs> touch_{};
  bool body_touches_target_ = false;
  double time_ = 0;
  unsigned long random_seed_ = 0;
};

}  // namespace bblib::evolution
