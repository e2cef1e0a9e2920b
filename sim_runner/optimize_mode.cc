// `bblib-sim optimize` (issue 7): CMA-ES over the walking-pattern parameters in simulation,
// starting from the handcrafted pattern; the best is stored on the server as a new parameter
// behavior (and configuration) with its evaluation, and compared with the start (epd, power,
// distance in the evaluation time), as the second paper's table does.
#include <cstdio>
#include <memory>

#include "core/behavior.h"
#include "core/sha256.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/mode_support.h"
#include "sim_runner/pattern_optimizer.h"
#include "sim_runner/run_modes.h"
#ifdef BBLIB_SIM_HAS_HTTP
#include "sim_runner/http_sink.h"
#endif

namespace bblib::sim {
namespace {

std::string EvaluationJson(const PatternEvaluation& e) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "{\"objective\":%.6g,\"epd_wh_m\":%.6g,\"power_w\":%.6g,\"distance_m\":%.6g,"
                "\"speed_mm_s\":%.6g,\"failure\":%s%s%s,\"parameters\":",
                e.objective, e.epd_wh_m, e.power_w, e.distance_m, e.speed_mm_s,
                e.failure.empty() ? "null" : "\"", e.failure.c_str(),
                e.failure.empty() ? "" : "\"");
  return buffer + ParametersCanonicalJson(GaitParamsToParameters(e.params)) + "}";
}

// The best pattern's cycles as experiences of a configuration of its own.
std::vector<ExperienceRecord> BestExperiences(const PatternEvaluation& best,
                                              const std::string& name, const std::string& source,
                                              std::uint64_t seed) {
  std::vector<ExperienceRecord> records = best.run.cycles;
  for (ExperienceRecord& r : records) {
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, "-s%llu-%06d", static_cast<unsigned long long>(seed),
                  r.cycle);
    r.configuration = name;
    r.params = best.params;
    r.source = source;
    r.setup = "sim";
    r.experience_id = name + suffix;
  }
  return records;
}

}  // namespace

int OptimizeMode(const OptimizeFlags& flags) {
  Result<Course> course = LoadCourseByName(flags.course);
  if (!course.ok()) return Fail(course.status());
  Result<NamedGait> start = LoadConfiguration(flags.start);
  if (!start.ok()) return Fail(start.status());
  OptimizeOptions options;
  options.speed_mm_s = flags.speed;
  options.objective = flags.objective;
  options.eval_seconds = flags.eval_seconds;
  options.generations = flags.generations;
  options.lambda = flags.lambda;
  options.sigma0 = flags.sigma;
  options.seed = flags.seed;
  options.threads = flags.threads;
  if (!flags.quiet)
    options.progress = [](int generation, int evaluations, double best) {
      std::fprintf(stderr, "[optimize] generation %d, %d evaluations, best %.4f\n", generation,
                   evaluations, best);
    };
  // Everything that can be refused is checked before the search.
  if (Result<double> check = ObjectiveValue(flags.objective, {}); !check.ok())
    return Fail(check.status());
#ifdef BBLIB_SIM_HAS_HTTP
  std::unique_ptr<HttpSink> http;
  if (!flags.server.empty()) {
    Result<std::unique_ptr<HttpSink>> opened = HttpSink::Open(flags.server, flags.token);
    if (!opened.ok()) return Fail(opened.status());
    http = std::move(*opened);
  }
#else
  if (!flags.server.empty())
    return Fail(FailedPrecondition("--server: this build has no HTTP client (clients/cpp)"));
#endif
  OdeThreadScope ode;
  Result<OptimizeResult> r = OptimizePattern(*course, start->params, options);
  if (!r.ok()) return Fail(r.status());
  char speed[32];
  std::snprintf(speed, sizeof speed, "%g", flags.speed);
  const std::string tag = course->name + "_" + flags.objective + speed;
  const std::string name =
      !flags.name.empty()
          ? flags.name
          : "optimized_" + tag + "-" +
                Sha256Hex(ParametersCanonicalJson(GaitParamsToParameters(r->best.params)))
                    .substr(0, 8);
  const std::vector<ExperienceRecord> records =
      BestExperiences(r->best, name, "optimize_" + tag, flags.seed);
  std::vector<ExperienceSink*> sinks;
  std::unique_ptr<StreamSink> file;
  if (!flags.out.empty()) {
    Result<std::unique_ptr<StreamSink>> opened = StreamSink::Open(flags.out);
    if (!opened.ok()) return Fail(opened.status());
    file = std::move(*opened);
    sinks.push_back(file.get());
  }
#ifdef BBLIB_SIM_HAS_HTTP
  if (http) sinks.push_back(http.get());
#endif
  TeeSink sink(sinks);
  for (const ExperienceRecord& record : records)
    if (Status s = sink.Write(record); !s.ok()) return Fail(s);
  if (Status s = sink.Flush(); !s.ok()) return Fail(s);

  if (flags.json) {
    std::printf(
        "{\"optimize\":{\"course\":\"%s\",\"speed_mm_s\":%g,\"objective\":\"%s\","
        "\"eval_seconds\":%g,\"generations\":%d,\"evaluations\":%d,\"name\":\"%s\","
        "\"stored_experiences\":%zu,\"start\":%s,\"best\":%s}}\n",
        course->name.c_str(), flags.speed, flags.objective.c_str(), flags.eval_seconds,
        r->generations, r->evaluations, name.c_str(),
        flags.server.empty() ? std::size_t{0} : records.size(), EvaluationJson(r->start).c_str(),
        EvaluationJson(r->best).c_str());
  } else {
    std::printf(
        "optimize on %s at %g mm/s, objective %s, %d generations, %d evaluations of "
        "%g s\n",
        course->name.c_str(), flags.speed, flags.objective.c_str(), r->generations, r->evaluations,
        flags.eval_seconds);
    std::printf("  %-34s %9s %9s %8s %11s %10s\n", "pattern", "epd Wh/m", "power W", "dist m",
                "speed mm/s", "objective");
    for (const auto* e : {&r->start, &r->best})
      std::printf("  %-34s %9.3f %9.1f %8.2f %11.1f %10.3f%s%s\n",
                  e == &r->start ? start->name.c_str() : name.c_str(), e->epd_wh_m, e->power_w,
                  e->distance_m, e->speed_mm_s, e->objective, e->failure.empty() ? "" : "  ",
                  e->failure.c_str());
    std::printf("  best parameters: %s\n",
                ParametersCanonicalJson(GaitParamsToParameters(r->best.params)).c_str());
    if (!flags.server.empty())
      std::printf("  stored %s with %zu experiences (setup sim) on %s\n", name.c_str(),
                  records.size(), flags.server.c_str());
  }
  return 0;
}

}  // namespace bblib::sim
