#include "sim_runner/mode_support.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "sim_runner/configuration_file.h"
#include "sim_runner/svg_plot.h"

namespace bblib::sim {
namespace {

std::mutex g_stderr;

void PrintHumanCycle(const ExperienceRecord& r) {
  const CycleResult& c = r.result;
  std::printf(
      "t %6.1f  cycle %3d  %-14s hazard %+.2f slope %+5.1f/%+5.1f rough %.2f | vx %5.1f "
      "turn %+5.1f h %3.0f ssm %4.0f dsa %4.1f P %5.1f epd %.2f vib %4.1f %s\n",
      r.t, r.cycle, r.configuration.c_str(), c.state[kStepHazard], c.state[kSlopeX],
      c.state[kSlopeY], c.state[kRoughness], c.mean[kVelocityX], c.mean[kTurnRate],
      c.mean[kBodyHeight], c.mean[kSsm], c.mean[kDsa], c.mean[kPower], c.mean[kEpd],
      c.mean[kBodyVibration], r.failure ? r.failure_reason.c_str() : "");
}

}  // namespace

int Fail(const Status& s) {
  std::fprintf(stderr, "bblib-sim: %s\n", s.ToString().c_str());
  return s.code() == StatusCode::kNotFound || s.code() == StatusCode::kInvalidArgument ? 2 : 1;
}

// A progress line on stderr at most every 5 s of wall clock: distance along the path, cycles,
// failures and the real-time factor. Wall-clock figures go to stderr only.
std::function<void(const ProgressInfo&)> ProgressLine(const std::string& label) {
  auto start =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  auto last = std::make_shared<double>(0.0);
  return [label, start, last](const ProgressInfo& p) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
    if (wall - *last < 5) return;
    *last = wall;
    std::lock_guard<std::mutex> lock(g_stderr);
    std::fprintf(stderr, "[%s] %.1f/%.1f m, t %.0f s, %d cycles, %s, %.0fx real time\n",
                 label.c_str(), p.progress, p.path_length, p.t, p.cycles,
                 p.failed ? "failed" : "0 failures", p.t / std::max(wall, 1e-6));
  };
}

// Runs the jobs on `threads` threads (each with its own ODE thread data); `sink` is used
// directly with one thread, else each job's experiences are written after all, in job order.
void RunJobs(std::vector<Job>& jobs, int threads, ExperienceSink* sink, bool quiet) {
  std::atomic<std::size_t> next{0};
  const bool stream = threads <= 1;
  auto worker = [&]() {
    OdeThreadScope ode;
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      Job& job = jobs[i];
      if (!quiet) job.options.progress = ProgressLine(job.label);
      std::unique_ptr<ConfigurationChooser> chooser = job.chooser();
      Simulation sim(job.course, job.options);
      job.result = sim.Run(*chooser, stream ? sink : nullptr);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(threads, 1); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (stream || sink == nullptr) return;
  for (Job& job : jobs) {
    if (!job.result.ok()) continue;
    for (const ExperienceRecord& r : job.result->cycles) {
      if (Status s = sink->Write(r); !s.ok()) {
        job.result = s;
        break;
      }
    }
  }
  (void)sink->Flush();
}

// Prints a finished job (lines or JSON) and writes its pictures.
int Report(const Job& job, const CommonFlags& flags, const std::string& suffix) {
  if (!job.result.ok()) return Fail(job.result.status().Prefixed(job.label));
  const RunResult& run = *job.result;
  for (const ExperienceRecord& r : run.cycles) {
    if (flags.json)
      std::printf("%s\n", CycleLine(r).c_str());
    else if (!flags.quiet)
      PrintHumanCycle(r);
  }
  if (flags.json) {
    std::printf("%s\n", SummaryLine(run.summary).c_str());
  } else {
    const RunSummary& s = run.summary;
    char where[96] = "";
    if (!s.failure.empty())
      std::snprintf(where, sizeof where, " at (%.2f, %.2f) m, %.2f m along the path", s.failure_x,
                    s.failure_y, s.distance_m);
    std::printf(
        "[%s] %.2f m of %.2f in %.1f s, %d cycles, %s%s; scores: position accuracy "
        "%.0f %%, energy efficiency %.0f %%, stability %.0f %%, completed: %s\n",
        job.label.c_str(), s.distance_m, job.course.PathLength(), s.time_s, s.cycles,
        s.completed         ? "completed"
        : s.failure.empty() ? "not completed"
                            : s.failure.c_str(),
        where, s.position_accuracy, s.energy_efficiency, s.stability, s.completed ? "yes" : "no");
  }
  std::fflush(stdout);
  auto with_suffix = [&suffix](const std::string& file) {
    if (suffix.empty()) return file;
    const auto dot = file.rfind('.');
    return dot == std::string::npos ? file + suffix
                                    : file.substr(0, dot) + suffix + file.substr(dot);
  };
  if (!flags.svg.empty())
    if (Status s = WriteTextFile(with_suffix(flags.svg), PlanViewSvg(job.course, run, job.label));
        !s.ok())
      return Fail(s);
  if (!flags.plot.empty())
    if (Status s = WriteTextFile(with_suffix(flags.plot), FeaturePlotSvg(run, job.label)); !s.ok())
      return Fail(s);
  return 0;
}

Result<Course> LoadCourseByName(const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(const std::string path, ResolveDataFile(name, "courses"));
  return LoadCourse(path);
}
}  // namespace bblib::sim
