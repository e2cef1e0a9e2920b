#include "sim_runner/run_modes.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "sim_runner/bench.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/operator_profile.h"
#include "sim_runner/svg_plot.h"
#ifdef BBLIB_SIM_HAS_HTTP
#include "sim_runner/http_sink.h"
#include "sim_runner/server_chooser.h"
#endif

namespace bblib::sim {
namespace {

int Fail(const Status& s) {
  std::fprintf(stderr, "bblib-sim: %s\n", s.ToString().c_str());
  return s.code() == StatusCode::kNotFound || s.code() == StatusCode::kInvalidArgument ? 2 : 1;
}

// One independent simulation: a course, options and the chooser to drive it.
struct Job {
  std::string label;
  Course course;
  SimulationOptions options;
  std::function<std::unique_ptr<ConfigurationChooser>()> chooser;
  Result<RunResult> result = Status(StatusCode::kInternal, "not run");
};

std::mutex g_stderr;

// A progress line on stderr at most every 5 s of wall clock: distance along the path, cycles,
// failures and the real-time factor. Wall-clock figures go to stderr only.
std::function<void(const ProgressInfo&)> ProgressLine(const std::string& label) {
  auto start = std::make_shared<std::chrono::steady_clock::time_point>(
      std::chrono::steady_clock::now());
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

void PrintHumanCycle(const ExperienceRecord& r) {
  const CycleResult& c = r.result;
  std::printf("t %6.1f  cycle %3d  %-14s hazard %+.2f slope %+5.1f/%+5.1f rough %.2f | vx %5.1f "
              "turn %+5.1f h %3.0f ssm %4.0f dsa %4.1f P %5.1f epd %.2f vib %4.1f %s\n",
              r.t, r.cycle, r.configuration.c_str(), c.state[kStepHazard], c.state[kSlopeX],
              c.state[kSlopeY], c.state[kRoughness], c.mean[kVelocityX], c.mean[kTurnRate],
              c.mean[kBodyHeight], c.mean[kSsm], c.mean[kDsa], c.mean[kPower], c.mean[kEpd],
              c.mean[kBodyVibration], r.failure ? r.failure_reason.c_str() : "");
}

// Prints a finished job (lines or JSON) and writes its pictures.
int Report(const Job& job, const CommonFlags& flags, const std::string& suffix) {
  if (!job.result.ok()) return Fail(job.result.status().Prefixed(job.label));
  const RunResult& run = *job.result;
  for (const ExperienceRecord& r : run.cycles) {
    if (flags.json) std::printf("%s\n", CycleLine(r).c_str());
    else if (!flags.quiet) PrintHumanCycle(r);
  }
  if (flags.json) {
    std::printf("%s\n", SummaryLine(run.summary).c_str());
  } else {
    const RunSummary& s = run.summary;
    std::printf("[%s] %.2f m of %.2f in %.1f s, %d cycles, %s; scores: position %.0f %%, "
                "energy %.0f %%, stability %.0f %%\n",
                job.label.c_str(), s.distance_m, job.course.PathLength(), s.time_s, s.cycles,
                s.completed ? "completed" : s.failure.empty() ? "not completed" : s.failure.c_str(),
                s.position_accuracy, s.energy_efficiency, s.stability);
  }
  std::fflush(stdout);
  auto with_suffix = [&suffix](const std::string& file) {
    if (suffix.empty()) return file;
    const auto dot = file.rfind('.');
    return dot == std::string::npos ? file + suffix : file.substr(0, dot) + suffix + file.substr(dot);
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

}  // namespace

int RunMode(const RunFlags& flags) {
  Result<Course> course = LoadCourseByName(flags.common.course);
  if (!course.ok()) return Fail(course.status());
  Result<NamedGait> gait = LoadConfiguration(flags.config);
  if (!gait.ok()) return Fail(gait.status());
  for (const std::string& p : gait->ignored)
    std::fprintf(stderr, "bblib-sim: %s: parameter %s is not used by the generator\n",
                 gait->name.c_str(), p.c_str());
  std::unique_ptr<StreamSink> sink;
  if (!flags.out.empty()) {
    Result<std::unique_ptr<StreamSink>> opened = StreamSink::Open(flags.out);
    if (!opened.ok()) return Fail(opened.status());
    sink = std::move(*opened);
  }
  std::vector<Job> jobs(1);
  Job& job = jobs[0];
  job.course = *course;
  job.label = course->name + " " + gait->name;
  job.options.seed = flags.common.seed;
  job.options.max_time = flags.common.max_time;
  job.options.source = "run_" + course->name + "_" + gait->name;
  const Decision decision{gait->name, gait->params};
  job.chooser = [decision] { return std::make_unique<FixedChooser>(decision); };
  RunJobs(jobs, 1, sink.get(), flags.common.quiet || flags.common.json);
  return Report(job, flags.common, "");
}

int OperatorMode(const OperatorFlags& flags) {
  Result<Course> course = LoadCourseByName(flags.common.course);
  if (!course.ok()) return Fail(course.status());
  std::unique_ptr<ExperienceSink> sink;
  if (!flags.server.empty()) {
#ifdef BBLIB_SIM_HAS_HTTP
    Result<std::unique_ptr<HttpSink>> http = HttpSink::Open(flags.server, flags.token);
    if (!http.ok()) return Fail(http.status());
    sink = std::move(*http);
#else
    return Fail(FailedPrecondition("--server: this build has no HTTP sink (clients/cpp was not "
                                   "built); use --out FILE"));
#endif
  } else {
    Result<std::unique_ptr<StreamSink>> file = StreamSink::Open(flags.out);
    if (!file.ok()) return Fail(file.status());
    sink = std::move(*file);
  }
  std::vector<Job> jobs;
  for (const std::string& op : flags.operators) {
    for (int k = 0; k < std::max(flags.runs, 1); ++k) {
      const std::uint64_t seed = flags.common.seed + static_cast<std::uint64_t>(k);
      // One source per operator: with several operators a given --source gets the operator's
      // name appended, so their experience ids (source, seed, cycle) never collide.
      const std::string source = flags.source.empty() ? course->name + "_" + op
                                 : flags.operators.size() > 1 ? flags.source + "_" + op
                                                        : flags.source;
      Result<std::unique_ptr<OperatorProfile>> check = OperatorProfile::Create(op, source, seed);
      if (!check.ok()) return Fail(check.status());
      Job job;
      job.course = *course;
      job.label = source + " s" + std::to_string(seed);
      job.options.seed = seed;
      job.options.max_time = flags.common.max_time;
      job.options.source = source;
      job.chooser = [op, source, seed]() -> std::unique_ptr<ConfigurationChooser> {
        return std::move(OperatorProfile::Create(op, source, seed)).value();
      };
      jobs.push_back(std::move(job));
    }
  }
  // Experiences go to the sink; with --out - they are stdout, so the cycle lines stay off it.
  CommonFlags report = flags.common;
  if (!report.json) report.quiet = true;  // summaries only; the cycles are in the sink
  if (flags.out == "-" && flags.server.empty()) report.json = false;
  RunJobs(jobs, flags.common.threads, sink.get(), flags.common.quiet);
  int code = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string suffix = jobs.size() > 1 ? "_" + std::to_string(i) : "";
    if (flags.out == "-" && flags.server.empty()) {
      // The summaries go to stderr so that stdout holds only experiences.
      if (jobs[i].result.ok())
        std::fprintf(stderr, "%s\n", SummaryLine(jobs[i].result->summary).c_str());
    }
    code = std::max(code, Report(jobs[i], report, suffix));
  }
  return code;
}

int AutoMode(const AutoFlags& flags) {
#ifdef BBLIB_SIM_HAS_HTTP
  Result<Course> course = LoadCourseByName(flags.common.course);
  if (!course.ok()) return Fail(course.status());
  Result<NamedGait> fallback = LoadConfiguration(flags.fallback);
  if (!fallback.ok()) return Fail(fallback.status());
  Result<std::unique_ptr<ServerChooser>> chooser =
      ServerChooser::Open(flags.server, flags.token, {fallback->name, fallback->params});
  if (!chooser.ok()) return Fail(chooser.status());
  std::unique_ptr<StreamSink> sink;
  if (!flags.out.empty()) {
    Result<std::unique_ptr<StreamSink>> opened = StreamSink::Open(flags.out);
    if (!opened.ok()) return Fail(opened.status());
    sink = std::move(*opened);
  }
  Job job;
  job.course = *course;
  job.label = "auto " + course->name;
  job.options.seed = flags.common.seed;
  job.options.max_time = flags.common.max_time;
  job.options.source = "auto_" + course->name;
  if (!flags.common.quiet && !flags.common.json) job.options.progress = ProgressLine(job.label);
  OdeThreadScope ode;
  Simulation sim(job.course, job.options);
  job.result = sim.Run(**chooser, sink.get());
  if ((*chooser)->misses() > 0)
    std::fprintf(stderr, "bblib-sim: the server had no answer for %d cycles (last: %s)\n",
                 (*chooser)->misses(), (*chooser)->last_reason().c_str());
  return Report(job, flags.common, "");
#else
  (void)flags;
  return Fail(FailedPrecondition("auto: this build has no HTTP client (clients/cpp)"));
#endif
}

int BenchMode(const BenchFlags& flags) {
  OdeThreadScope ode;
  Result<Course> course = LoadCourseByName(flags.course);
  if (!course.ok()) return Fail(course.status());
  Result<NamedGait> gait = LoadConfiguration(flags.config);
  if (!gait.ok()) return Fail(gait.status());
  Result<BenchResult> r =
      RunBench(*course, {gait->name, gait->params}, flags.seconds, flags.rounds, {});
  if (!r.ok()) return Fail(r.status());
  if (flags.json) {
    std::printf("{\"bench\":{\"course\":\"%s\",\"step_s\":%g,\"iterations\":%d,\"sim_s\":%g,"
                "\"bare_rtf\":%.1f,\"full_rtf\":%.1f,\"ratio\":%.3f}}\n",
                course->name.c_str(), r->step, r->iterations, r->sim_seconds, r->bare_rtf,
                r->full_rtf, r->ratio);
  } else {
    std::printf("bench on %s, %g s simulated, step %g s, %d iterations, one thread, CPU time\n"
                "  bare ODE world (same bodies): %6.1fx real time\n"
                "  full runner (%s):      %6.1fx real time\n"
                "  ratio full / bare:            %6.3f  (targets: full >= 25x, ratio >= 0.85)\n",
                course->name.c_str(), r->sim_seconds, r->step, r->iterations, r->bare_rtf,
                gait->name.c_str(), r->full_rtf, r->ratio);
  }
  return r->full_rtf >= 25 && r->ratio >= 0.85 ? 0 : 3;
}

int ListMode() {
  std::printf("courses (%s/courses):", DataDir().c_str());
  for (const auto& n : ListDataFiles("courses")) std::printf(" %s", n.c_str());
  std::printf("\nconfigurations (%s/configurations):", DataDir().c_str());
  for (const auto& n : ListDataFiles("configurations")) std::printf(" %s", n.c_str());
  std::printf("\noperators:");
  for (const auto& id : OperatorProfile::Ids()) {
    auto op = OperatorProfile::Create(id, id, 1);
    std::printf(" %s (%s)", id.c_str(), (*op)->style().c_str());
  }
  std::printf("\n");
  return 0;
}

}  // namespace bblib::sim
