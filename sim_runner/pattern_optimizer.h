// Optimization of a walking pattern in simulation (issue 7, `bblib-sim optimize`): CMA-ES
// (cmaes.h) over the walking-pattern parameters of the paper's table except SpeedX, which is
// held at the requested speed, each normalized to [0, 1] over its range (so the box bounds are
// the table's ranges), starting from a given pattern (the handcrafted one). A candidate is
// evaluated by walking it for `eval_seconds` on the course with the trajectory follower; the
// objective `epd` is the run's energy (power model, whole run) over the distance walked along
// the path, the distance counted up to 110 % of the requested speed times the time (so outrunning
// the command is not rewarded), a failure or a run under 10 cm counting as 10 Wh/m. Candidates of a
// generation run on `threads` threads (each simulation is deterministic on its own, so the result
// does not depend on the thread count). Parameters are rounded to a fixed grid before evaluation (1
// ms, 0.1 mm, 0.01 deg, 1e-3), so a stored pattern is exactly the one evaluated. Deterministic for
// a given seed. Thread-compatible; failures are Status values.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim_runner/simulation.h"

namespace bblib::sim {

struct OptimizeOptions {
  double speed_mm_s = 50;  // SpeedX of every candidate
  std::string objective = "epd";
  double eval_seconds = 30;  // simulated seconds per candidate
  int generations = 12;
  int lambda = 0;          // 0: CMA-ES's default, 4 + floor(3 ln 10) = 10
  double sigma0 = 0.15;    // initial step size, in units of the parameters' ranges
  std::uint64_t seed = 1;  // of CMA-ES and of every simulation (common random numbers)
  int threads = 1;
  // Called after each generation: generation, evaluations so far, best objective so far.
  std::function<void(int, int, double)> progress;
};

// One pattern walked for eval_seconds.
struct PatternEvaluation {
  GaitParams params;
  double objective = 0;
  double epd_wh_m = 0;    // run energy / distance along the path
  double power_w = 0;     // mean power over the run
  double distance_m = 0;  // along the path in eval_seconds
  double speed_mm_s = 0;  // distance / time
  double energy_wh = 0;
  double counted_distance_m = 0;  // what the objective counts (see above)
  std::string failure;            // empty: none
  RunResult run;                  // its cycles (the experiences to store)
};

struct OptimizeResult {
  PatternEvaluation start;  // the pattern the search started from
  PatternEvaluation best;   // the best evaluated (the start if nothing beat it)
  int generations = 0;
  int evaluations = 0;
  std::vector<double> best_per_generation;
};

// The objective's value of an evaluated pattern ("epd" only, for now).
Result<double> ObjectiveValue(const std::string& objective, const PatternEvaluation& e);

// Walks `params` (SpeedX replaced by options.speed_mm_s) on `course` for eval_seconds.
Result<PatternEvaluation> EvaluatePattern(const Course& course, const GaitParams& params,
                                          const OptimizeOptions& options);

Result<OptimizeResult> OptimizePattern(const Course& course, const GaitParams& start,
                                       const OptimizeOptions& options);

}  // namespace bblib::sim
