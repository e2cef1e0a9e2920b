#include "sim_runner/robot_controller.h"

namespace bblib::sim {

RobotController::RobotController(const LegGeometry& geometry, const GaitParams& params)
    : gait_(geometry, params), previous_(gait_.Targets()) {}

bool RobotController::Update(double dt, const MotionCommand& command, Hexapod* robot) {
  const bool cycle_ended = gait_.Advance(dt, command);
  const JointTargets q = gait_.Targets();
  // qdot_des = (q(t) - q(t - dt)) / dt: the servo's velocity feedforward.
  JointTargets qdot;
  for (int leg = 0; leg < kLegs; ++leg)
    for (int k = 0; k < kJointsPerLeg; ++k) qdot[leg][k] = (q[leg][k] - previous_[leg][k]) / dt;
  previous_ = q;
  robot->ApplyTargets(q, qdot);
  return cycle_ended;
}

}  // namespace bblib::sim
