// One simulated traversal of a course (SPEC section 8): the hexapod, its gait and the
// trajectory follower on the course's path, failure detection, and per step cycle the state
// context (grid map, ROI, terrain features, sampled four times a cycle) and the performance
// features, reported as one experience per cycle of constant parametrization. A chooser picks
// the configuration at every cycle boundary (a fixed one for `run`, an operator profile, or
// later the server's answer). Deterministic for a given course, options, seed and chooser.
// Owns its world; thread-compatible (one Simulation per thread, each with an OdeThreadScope).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim_runner/course.h"
#include "sim_runner/experience_sink.h"
#include "sim_runner/physics_world.h"
#include "sim_runner/power_model.h"
#include "sim_runner/trajectory_follower.h"

namespace bblib::sim {

struct Decision {
  std::string name;
  GaitParams params;
};

// What a chooser sees at a cycle boundary.
struct CycleContext {
  int cycle = 0;  // index of the cycle about to start
  double t = 0;
  double progress = 0;                // m along the path
  TerrainFeatures ahead;              // features of the ROI now
  MotionCommand command;              // the follower's current command
  const CycleResult* last = nullptr;  // the cycle that just ended (null before the first)
};

class ConfigurationChooser {
 public:
  virtual ~ConfigurationChooser() = default;
  virtual Decision Choose(const CycleContext& context) = 0;
  // How this chooser drives along the path.
  virtual FollowerSettings Follower() const { return {}; }
};

// Always the same configuration.
class FixedChooser : public ConfigurationChooser {
 public:
  explicit FixedChooser(Decision decision) : decision_(std::move(decision)) {}
  Decision Choose(const CycleContext&) override { return decision_; }

 private:
  Decision decision_;
};

struct ProgressInfo {
  double t = 0, progress = 0, path_length = 0;
  int cycles = 0;
  bool failed = false;
};

struct SimulationOptions {
  std::uint64_t seed = 1;
  double max_time = 600;       // simulated s
  std::string source = "run";  // source tag and experience id prefix
  std::string setup = "sim";
  // Prefix of the experience ids (<prefix>-s<seed>-<cycle>); empty: the source. The autonomous
  // mode puts the library's size in it, so that a rerun on a grown library makes new ids.
  std::string id_prefix;
  PhysicsSettings physics;
  ServoSettings servo;
  LegGeometry geometry;
  PowerModel power;
  double map_noise = 0.005;                           // m, std of a map cell's height
  double stuck_time = 30;                             // s without 5 cm of progress
  double tip_angle_deg = 60;                          // body tilt that counts as tipped over
  double fallen_contact_s = 1;                        // s of belly contact that count as fallen
  std::function<void(const ProgressInfo&)> progress;  // called every simulated second
};

struct TrackPoint {
  double x = 0, y = 0, t = 0;
  int configuration = 0;  // index into RunResult::configurations
};

struct RunResult {
  RunSummary summary;
  std::vector<ExperienceRecord> cycles;
  std::vector<TrackPoint> track;
  std::vector<std::string> configurations;  // in order of first use
  bool has_failure_point = false;
  Eigen::Vector2d failure_point = Eigen::Vector2d::Zero();
};

class Simulation {
 public:
  Simulation(Course course, SimulationOptions options);

  // Runs until the path is done, a failure, or max_time. Every cycle goes to `sink` when
  // given; a sink error stops the run and is returned.
  Result<RunResult> Run(ConfigurationChooser& chooser, ExperienceSink* sink);

 private:
  Course course_;
  SimulationOptions options_;
};

}  // namespace bblib::sim
