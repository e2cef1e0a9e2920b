// What the modes of `bblib-sim` share (run_modes.cc, auto_mode.cc, optimize_mode.cc): a job
// (one independent simulation), running jobs on threads, the progress line, printing a finished
// run with its pictures, and errors as exit codes. Wall-clock figures go to stderr only.
// Functions are thread-safe where they say so.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim_runner/run_modes.h"
#include "sim_runner/simulation.h"

namespace bblib::sim {

// Prints `s` on stderr and returns the exit code: 2 for bad input or an unknown name, else 1.
int Fail(const Status& s);

// One independent simulation: a course, options and the chooser to drive it.
struct Job {
  std::string label;
  Course course;
  SimulationOptions options;
  std::function<std::unique_ptr<ConfigurationChooser>()> chooser;
  Result<RunResult> result = Status(StatusCode::kInternal, "not run");
};

// A progress line on stderr at most every 5 s of wall clock: distance along the path, cycles,
// failures and the real-time factor (thread-safe: lines do not mix).
std::function<void(const ProgressInfo&)> ProgressLine(const std::string& label);

// Runs the jobs on `threads` threads (each with its own ODE thread data); `sink` is used
// directly with one thread, else each job's experiences are written after all, in job order.
void RunJobs(std::vector<Job>& jobs, int threads, ExperienceSink* sink, bool quiet);

// Prints a finished job (cycle lines or JSON, then the summary with the scores, the failure and
// where) and writes its pictures (file names get `suffix` before the extension).
int Report(const Job& job, const CommonFlags& flags, const std::string& suffix);

// A shipped course by name, or a course file.
Result<Course> LoadCourseByName(const std::string& name);

}  // namespace bblib::sim
