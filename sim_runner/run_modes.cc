#include "sim_runner/run_modes.h"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "sim_runner/bench.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/mode_support.h"
#include "sim_runner/operator_profile.h"
#ifdef BBLIB_SIM_HAS_HTTP
#include "sim_runner/http_sink.h"
#endif

namespace bblib::sim {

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
    return Fail(
        FailedPrecondition("--server: this build has no HTTP sink (clients/cpp was not "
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
      const std::string source = flags.source.empty()         ? course->name + "_" + op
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
    std::printf(
        "{\"bench\":{\"course\":\"%s\",\"step_s\":%g,\"iterations\":%d,\"sim_s\":%g,"
        "\"bare_rtf\":%.1f,\"full_rtf\":%.1f,\"ratio\":%.3f}}\n",
        course->name.c_str(), r->step, r->iterations, r->sim_seconds, r->bare_rtf, r->full_rtf,
        r->ratio);
  } else {
    std::printf(
        "bench on %s, %g s simulated, step %g s, %d iterations, one thread, CPU time\n"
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
