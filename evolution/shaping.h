// The incremental-shaping hill climber of Auerbach & Bongard (GECCO 2009, section 2.3, Fig. 2):
//   p = random CTRNN, evaluated; loop until Done (CPU budget, target beyond max_distance, or a
//   generation cap): child c = Mutate(p); accept c when Fitness(c) >= Fitness(p) and (Success(c)
//   or PreviousSuccess(c)); after 100 generations without success ease the environment (the
//   evaluation time grows by 100 steps) and re-evaluate p; while p succeeds, move the target
//   1 cm further and re-evaluate p.
// Before the first success there is no previous environment, and the success clause would keep
// the climber from ever moving; it applies from the first success on (docs/evolution.md).
// Deterministic for a seed (the CPU budget only decides where it stops). Thread-safe: each run
// owns its state; runs may go in parallel threads (each with an OdeScope).
#pragma once

#include <cstdint>
#include <vector>

#include "core/status.h"
#include "evolution/ctrnn.h"
#include "evolution/episode.h"
#include "evolution/task.h"

namespace bblib::evolution {

struct ShapingOptions {
  std::uint64_t seed = 1;
  double cpu_budget_seconds = 60;  // CPU time of the calling thread
  long max_generations = -1;       // -1: no cap (tests cap it)
  int initial_steps = 100;         // evaluation time, time steps
  int ease_steps = 100;            // added per failure (Fig. 2 line 18; the text says 10)
  int failure_generations = 100;
  double harden_distance = 0.01;   // m
  double max_distance = 10;        // m
  bool keep_log = false;
};

struct GenerationRecord {
  long generation = 0;
  double parent_fitness = 0;
  double child_fitness = 0;
  bool child_success = false;
  bool child_previous_success = false;
  bool accepted = false;
  double distance = 0;
  int steps = 0;
};

struct ShapingResult {
  CtrnnGenome best;
  double start_distance = 0;
  double final_distance = 0;         // the target distance at the end (the adaptation rate)
  double last_success_distance = -1; // farthest distance succeeded at (-1: never)
  long generations = 0;
  long evaluations = 0;
  int eval_steps = 0;                // evaluation time at the end
  int hardenings = 0;
  int easings = 0;
  double cpu_seconds = 0;
  double specialization = 0;         // touch share until the grasp (see RunShaping)
  bool specialization_measured = false;
  std::vector<GenerationRecord> log; // keep_log only
};

// Runs one shaping run. At the end, when the run ever succeeded, the specialization metric is
// the best controller's touch share until its first grasp at the last distance it succeeded
// at; otherwise the touch share over its whole evaluation at the final distance (not measured).
Result<ShapingResult> RunShaping(const TaskSetup& task, const ShapingOptions& options);

// CPU seconds used by the calling thread.
double ThreadCpuSeconds();

}  // namespace bblib::evolution
