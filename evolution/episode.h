// One evaluation of a CTRNN on the segmented robot (Auerbach & Bongard 2009, eqs. 2 and 3):
// each time step reads the sensors, steps the controller (the CTRNN as a Bagel graph on the graph
// evaluator, or the direct implementation), drives the 14 motors and steps ODE. It records
//   g(k) = T(LFF,k) & T(RFF,k) & D(LFF,k) > 0.89 & D(RFF,k) > 0.89              (eq. 3)
//   f = 1 + max_k H(k) if g(k) for some k, else max_k D(LFF,k) D(RFF,k)         (eq. 2)
//   success: some k with T(LFF,k) & T(RFF,k) & min(D(LFF,k), D(RFF,k)) >= 0.89 & H(k) > lift
// (Fig. 2, lines 19-24), with H the height of the target's lowest point above the ground, and the
// share of steps before the first grasp in which both front touch sensors fire (the
// specialization metric, section 2.4). It stops early when every robot body has been slower than
// kStillSpeed for kStillSteps steps (the robot "ceases to move") and, for the metric, at the
// first grasp. Pure function of its arguments (deterministic), thread-safe.
#pragma once

#include "core/status.h"
#include "evolution/ctrnn.h"
#include "evolution/task.h"

namespace bblib::evolution {

inline constexpr double kGraspDistance = 0.89;
inline constexpr double kLiftHeight = 0.05;   // m (docs/evolution.md: the paper's 1.5 is unitless)
inline constexpr double kStillSpeed = 0.01;   // m/s
inline constexpr int kStillSteps = 20;

struct EpisodeOptions {
  double distance = 0;         // target distance, m
  int steps = 100;             // evaluation time, time steps
  bool stop_at_grasp = false;  // for the specialization metric
  bool use_graph = true;       // false: DirectCtrnn (same equation, faster, for comparison)
};

struct EpisodeResult {
  double fitness = 0;
  bool grasped = false;     // g(k) for some k
  bool success = false;
  int steps = 0;            // time steps run
  bool stopped_early = false;
  double max_height = 0;    // max_k H(k)
  double max_distance_product = 0;
  int grasp_step = -1;      // first k with g(k)
  int touch_steps = 0;      // steps before the first grasp (all steps without one) with both
                            // front touch sensors firing
  int steps_before_grasp = 0;
  double TouchShare() const {
    return steps_before_grasp > 0 ? static_cast<double>(touch_steps) / steps_before_grasp : 0;
  }
};

// Fails only when the CTRNN graph cannot be compiled (a bug).
Result<EpisodeResult> RunEpisode(const CtrnnGenome& genome, const TaskSetup& task,
                                 const EpisodeOptions& options);

// Neuron -> motors: neurons 0/1 drive the front pair's sagittal/coronal DOF (both legs), 2/3 the
// middle pair, 4/5 the rear pair, 6 the front body joint, 7 the rear body joint.
std::array<double, kMotors> ExpandMotors(const std::vector<double>& neurons);

}  // namespace bblib::evolution
