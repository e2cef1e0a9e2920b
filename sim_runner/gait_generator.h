// The walking-pattern generator: turns a motion command (vx, vy, turn rate) and GaitParams into
// foot trajectories and joint targets, without physics. Every leg runs the same cycle of period
// T = swing / swing_fraction, shifted by a per-leg phase offset that PhaseShift blends from a
// tripod (0) to a wave gait (1). In stance a foot moves against the commanded body twist; in
// swing it goes from where it lifted off to a touchdown point LengthFactor of a stroke ahead of
// its neutral position, either lift-first (raise, advance, lower) or along a half-sine arc.
// Positions are in the level frame (body-fixed, before the posture's lean). Owns its state;
// thread-compatible; never fails (unreachable targets are pulled into the workspace).
#pragma once

#include <Eigen/Core>
#include <array>

#include "sim_runner/gait_params.h"
#include "sim_runner/leg_kinematics.h"

namespace bblib::sim {

// A motion command in the body's heading frame.
struct MotionCommand {
  double vx_mm_s = 0;
  double vy_mm_s = 0;
  double turn_deg_s = 0;
};

using FootArray = std::array<Eigen::Vector3d, kLegs>;
using JointTargets = std::array<LegAngles, kLegs>;

class GaitGenerator {
 public:
  GaitGenerator(const LegGeometry& geometry, const GaitParams& params);

  // New parameters; the cycle phase is kept, stance feet move to the new height gradually and to
  // the new footprint through their next swing.
  void SetParams(const GaitParams& params);
  const GaitParams& params() const { return params_; }

  // Advances the pattern by dt seconds; returns true when a step cycle ended in this interval.
  bool Advance(double dt, const MotionCommand& command);

  // Period of a step cycle (s), share of the cycle a foot is on the ground, and phases.
  double Period() const;
  double SwingFraction() const;
  double DutyFactor() const { return 1 - SwingFraction(); }
  double CyclePhase() const { return phase_; }
  double LegPhase(int leg) const;  // 0 at lift-off, in [0, 1)
  bool InSwing(int leg) const { return LegPhase(leg) < SwingFraction(); }

  // Neutral (mid-stroke) foot position in the level frame.
  Eigen::Vector3d Neutral(int leg) const;
  // Foot targets in the level frame and in the body frame (lean applied).
  const FootArray& FeetLevel() const { return feet_; }
  FootArray FeetBody() const;
  // Joint targets by IK for FeetBody().
  JointTargets Targets() const;

 private:
  double PhaseOffset(int leg) const;
  Eigen::Vector3d TouchdownPoint(int leg, const MotionCommand& command) const;
  void SwingFoot(int leg, double s, const MotionCommand& command);

  LegGeometry geometry_;
  GaitParams params_;
  double phase_ = 0;
  FootArray feet_;
  FootArray liftoff_;                   // where each foot left the ground in its current swing
  std::array<bool, kLegs> swinging_{};  // swing state at the last Advance
};

}  // namespace bblib::sim
