// Measures the performance features of SPEC section 3 over one step cycle (docs/simulation.md
// says how each is measured) and averages the state features sampled during it. Samples are
// taken every `sample_period` seconds from the ground-truth pose of the simulated body; power
// is integrated every physics step. Owns its accumulators; thread-compatible; never fails.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "sim_runner/gait_generator.h"
#include "sim_runner/hexapod.h"
#include "sim_runner/terrain_features.h"

namespace bblib::sim {

// Performance features in the order of the reference schema.
enum Perf {
  kVelocityX, kVelocityY, kTurnRate, kBodyHeight, kBodyWidth, kSsm, kDsa, kEpd, kPower,
  kBodyVibration, kPerfCount
};
const char* PerfName(int feature);  // "velocity_x", ...
// State features in schema order.
enum StateFeature { kStepHazard, kSlopeX, kSlopeY, kRoughness, kStateCount };
const char* StateName(int feature);  // "step_hazard", ...

// Welford's running mean and population std.
struct RunningStat {
  int n = 0;
  double mean = 0, m2 = 0;
  void Add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double Std() const { return n > 0 ? std::sqrt(m2 / n) : 0; }
};

struct CycleResult {
  std::array<double, kStateCount> state{};
  std::array<double, kPerfCount> mean{};
  std::array<double, kPerfCount> std{};
  double duration = 0;  // s
  double travel = 0;    // m, the epd distance
};

class CycleMeter {
 public:
  explicit CycleMeter(double sample_period = 0.02) : sample_period_(sample_period) {}

  // Starts a cycle at the robot's current pose.
  void Begin(const Hexapod& robot, double time);
  // Every physics step: integrates power (W) and, every sample_period, samples the features.
  void Step(const Hexapod& robot, double power, double dt, double time);
  // One state sample from the map.
  void AddState(const TerrainFeatures& features);
  // Closes the cycle (also a partial one, at a failure) at the robot's current pose.
  CycleResult End(const Hexapod& robot, const GaitGenerator& gait, double time) const;

 private:
  void Sample(const Hexapod& robot, double time);

  double sample_period_;
  double start_time_ = 0, last_sample_ = 0;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_velocity_ = Eigen::Vector3d::Zero();
  double last_yaw_ = 0;
  double energy_ = 0, window_energy_ = 0, window_time_ = 0;
  Eigen::Vector3d start_position_ = Eigen::Vector3d::Zero();
  double start_yaw_ = 0;
  std::array<RunningStat, kPerfCount> perf_{};
  std::array<RunningStat, kStateCount> state_{};
};

}  // namespace bblib::sim
