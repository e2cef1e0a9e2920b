#include "sim_runner/experience_json.h"

#include <cmath>

#include "core/canonical.h"

namespace bblib::sim {
namespace {

// Numbers rounded to 6 significant digits keep lines short and stable across platforms'
// last-bit differences; FormatNumber then writes the shortest form.
std::string Num(double v) {
  if (!std::isfinite(v)) v = 0;
  if (v == 0) return "0";
  const double scale = std::pow(10.0, 5 - std::floor(std::log10(std::abs(v))));
  return FormatNumber(std::round(v * scale) / scale);
}

std::string StateObject(const CycleResult& r) {
  std::string s = "{";
  for (int i = 0; i < kStateCount; ++i)
    s += (i ? "," : "") + JsonQuote(StateName(i)) + ":" + Num(r.state[i]);
  return s + "}";
}

std::string PerformanceObject(const CycleResult& r) {
  std::string s = "{";
  for (int i = 0; i < kPerfCount; ++i) {
    s += (i ? "," : "") + JsonQuote(PerfName(i)) + ":{\"mean\":" + Num(r.mean[i]) +
         ",\"std\":" + Num(r.std[i]) + "}";
  }
  return s + "}";
}

const char* Outcome(const ExperienceRecord& r) { return r.failure ? "failure" : "ok"; }

}  // namespace

std::string InlineConfiguration(const std::string& name, const GaitParams& params) {
  const std::string q = JsonQuote(name);
  return "{\"name\":" + q + ",\"merge_type\":\"wta\",\"behaviors\":{" + q +
         ":1},\"definitions\":[{\"name\":" + q + ",\"type\":\"parameter\",\"parameters\":" +
         ParametersCanonicalJson(GaitParamsToParameters(params)) + "}]}";
}

std::string ExperienceBody(const ExperienceRecord& r, bool inline_configuration) {
  return "{\"experience_id\":" + JsonQuote(r.experience_id) + ",\"configuration\":" +
         (inline_configuration ? InlineConfiguration(r.configuration, r.params)
                               : JsonQuote(r.configuration)) +
         ",\"setup\":" + JsonQuote(r.setup) + ",\"source\":" + JsonQuote(r.source) +
         ",\"outcome\":\"" + Outcome(r) + "\",\"state\":" + StateObject(r.result) +
         ",\"performance\":" + PerformanceObject(r.result) + "}";
}

std::string CycleLine(const ExperienceRecord& r) {
  return "{\"t\":" + Num(r.t) + ",\"cycle\":" + std::to_string(r.cycle) +
         ",\"configuration\":" + JsonQuote(r.configuration) + ",\"outcome\":\"" + Outcome(r) +
         "\",\"failure\":" + (r.failure ? JsonQuote(r.failure_reason) : "null") +
         ",\"progress_m\":" + Num(r.progress) +
         ",\"parameters\":" + ParametersCanonicalJson(GaitParamsToParameters(r.params)) +
         ",\"state\":" + StateObject(r.result) +
         ",\"performance\":" + PerformanceObject(r.result) + "}";
}

std::string SummaryLine(const RunSummary& s) {
  return "{\"summary\":{\"distance_m\":" + Num(s.distance_m) + ",\"time_s\":" + Num(s.time_s) +
         ",\"completed\":" + (s.completed ? "true" : "false") +
         ",\"failure\":" + (s.failure.empty() ? "null" : JsonQuote(s.failure)) +
         ",\"failure_at\":" +
         (s.failure.empty() ? std::string("null")
                            : "{\"x\":" + Num(s.failure_x) + ",\"y\":" + Num(s.failure_y) +
                                  ",\"progress_m\":" + Num(s.distance_m) + "}") +
         ",\"cycles\":" + std::to_string(s.cycles) + ",\"energy_wh\":" + Num(s.energy_wh) +
         ",\"scores\":{\"position_accuracy\":" + Num(s.position_accuracy) +
         ",\"energy_efficiency\":" + Num(s.energy_efficiency) +
         ",\"stability\":" + Num(s.stability) + "}}}";
}

}  // namespace bblib::sim
