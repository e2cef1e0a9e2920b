// `bblib-sim auto` (issue 7): the trajectory follower drives, the server's query chooses the
// configuration every step cycle, and the cycle's experience goes back to the server.
#include <cstdio>
#include <memory>

#include "sim_runner/configuration_file.h"
#include "sim_runner/mode_support.h"
#include "sim_runner/run_modes.h"
#ifdef BBLIB_SIM_HAS_HTTP
#include "sim_runner/http_sink.h"
#include "sim_runner/server_chooser.h"
#endif

namespace bblib::sim {

int AutoMode(const AutoFlags& flags) {
#ifdef BBLIB_SIM_HAS_HTTP
  Result<Course> course = LoadCourseByName(flags.common.course);
  if (!course.ok()) return Fail(course.status());
  Result<NamedGait> fallback = LoadConfiguration(flags.fallback);
  if (!fallback.ok()) return Fail(fallback.status());
  ServerChooserOptions options;
  options.casebase = flags.casebase;
  options.setups = flags.setups;
  if (flags.task_speed == "path")
    options.speed_target = SpeedTarget::kPath;
  else if (flags.task_speed != "command")
    return Fail(InvalidArgument("--task-speed must be 'command' or 'path'", "/task_speed"));
  if (!flags.weights.empty()) {
    Result<QueryWeights> weights = LoadQueryWeights(flags.weights);
    if (!weights.ok()) return Fail(weights.status());
    options.weights = *weights;
  }
  Result<std::unique_ptr<ServerChooser>> chooser =
      ServerChooser::Open(flags.server, flags.token, {fallback->name, fallback->params}, options);
  if (!chooser.ok()) return Fail(chooser.status());
  std::unique_ptr<StreamSink> file;
  if (!flags.out.empty()) {
    Result<std::unique_ptr<StreamSink>> opened = StreamSink::Open(flags.out);
    if (!opened.ok()) return Fail(opened.status());
    file = std::move(*opened);
  }
  std::unique_ptr<HttpSink> http;
  if (!flags.no_record) {
    Result<std::unique_ptr<HttpSink>> opened =
        HttpSink::Open(flags.server, flags.token, flags.casebase);
    if (!opened.ok()) return Fail(opened.status());
    http = std::move(*opened);
  }
  std::vector<ExperienceSink*> sinks;
  if (http) sinks.push_back(http.get());
  if (file) sinks.push_back(file.get());
  TeeSink sink(sinks);
  Job job;
  job.course = *course;
  job.label = "auto " + course->name;
  job.options.seed = flags.common.seed;
  job.options.max_time = flags.common.max_time;
  job.options.source = flags.source.empty() ? "auto_" + course->name : flags.source;
  job.options.id_prefix =
      job.options.source + "-e" + std::to_string((*chooser)->experiences_at_open());
  if (!flags.common.quiet && !flags.common.json) job.options.progress = ProgressLine(job.label);
  OdeThreadScope ode;
  Simulation sim(job.course, job.options);
  job.result = sim.Run(**chooser, sinks.empty() ? nullptr : &sink);
  if ((*chooser)->misses() > 0)
    std::fprintf(stderr, "bblib-sim: the server had no answer for %d cycles (last: %s)\n",
                 (*chooser)->misses(), (*chooser)->last_reason().c_str());
  if (http)
    std::fprintf(stderr, "bblib-sim: recorded %ld experiences on %s (%ld duplicates)\n",
                 http->stored(), flags.server.c_str(), http->duplicates());
  return Report(job, flags.common, "");
#else
  (void)flags;
  return Fail(FailedPrecondition("auto: this build has no HTTP client (clients/cpp)"));
#endif
}

}  // namespace bblib::sim
