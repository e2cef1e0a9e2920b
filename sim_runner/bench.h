// `bblib-sim bench`: the real-time factor of the full runner (gait, follower, features, map,
// experiences) on a course against a bare ODE world with the same bodies, terrain and
// contacts and no runner logic (servos holding the start pose), measured in one run on one
// thread in that thread's CPU time, so other processes on the machine do not count.
// Thread-compatible.
#pragma once

#include <string>

#include "core/status.h"
#include "sim_runner/simulation.h"

namespace bblib::sim {

struct BenchResult {
  double sim_seconds = 0;
  double bare_wall = 0, full_wall = 0;  // s of the thread's CPU time, best of the rounds
  double bare_rtf = 0, full_rtf = 0;    // simulated s per CPU s (one core)
  double ratio = 0;                     // full_rtf / bare_rtf
  double step = 0;
  int iterations = 0;
};

// Runs `rounds` alternating rounds of `sim_seconds` each of the bare world and of the runner
// with configuration `gait` on `course`, and keeps the fastest of each.
Result<BenchResult> RunBench(const Course& course, const Decision& gait, double sim_seconds,
                             int rounds, const SimulationOptions& options);

}  // namespace bblib::sim
