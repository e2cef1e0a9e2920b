// The motion control loop of the simulated robot: the gait generator's joint targets, with
// target rates by finite difference, sent to the hexapod's servos every physics step.
// Owns its generator; drives a Hexapod it does not own. Thread-compatible; never fails.
#pragma once

#include "sim_runner/gait_generator.h"
#include "sim_runner/hexapod.h"

namespace bblib::sim {

class RobotController {
 public:
  RobotController(const LegGeometry& geometry, const GaitParams& params);

  // Joint targets of the initial standing pose (to spawn the robot in).
  JointTargets InitialPose() const { return gait_.Targets(); }

  // Advances the pattern by dt under `command` and sets the servos; true when a step cycle ended.
  bool Update(double dt, const MotionCommand& command, Hexapod* robot);

  GaitGenerator& gait() { return gait_; }
  const GaitGenerator& gait() const { return gait_; }

 private:
  GaitGenerator gait_;
  JointTargets previous_;
};

}  // namespace bblib::sim
