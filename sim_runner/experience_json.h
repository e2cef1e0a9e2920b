// The runner's JSON text, written by hand with core/canonical.h (nlohmann-json is protocol/'s
// alone): the body of SPEC section 5's `POST /v1/casebases/{cb}/experiences` for one step
// cycle, and the per-cycle line and summary of `--json` (SPEC section 8). Pure functions over
// plain values, thread-safe.
#pragma once

#include <string>

#include "sim_runner/cycle_meter.h"
#include "sim_runner/gait_params.h"

namespace bblib::sim {

struct ExperienceRecord {
  std::string experience_id;  // unique and deterministic: <source>-s<seed>-<cycle, 6 digits>
  std::string configuration;  // configuration (and behavior) name
  GaitParams params;          // its parameters, for the inline definition
  std::string setup = "sim";
  std::string source;  // operator or run name, such as out_op3
  bool failure = false;
  std::string failure_reason;  // "tipped_over", "fallen", "stuck", "out_of_map" or empty
  int cycle = 0;
  double t = 0;         // simulated time at the end of the cycle (s)
  double progress = 0;  // m along the path at the end of the cycle
  CycleResult result;
};

// {"experience_id":..,"configuration":..,"setup":..,"source":..,"outcome":..,"state":{..},
//  "performance":{"velocity_x":{"mean":..,"std":..},..}}. With `inline_configuration` the
// configuration is the object of POST .../configurations plus "definitions" (its behavior).
std::string ExperienceBody(const ExperienceRecord& record, bool inline_configuration);

// The inline configuration object alone.
std::string InlineConfiguration(const std::string& name, const GaitParams& params);

// One `--json` line: state, performance, outcome, configuration, t (and cycle, progress_m,
// failure, the configuration's parameters); nothing that depends on the wall clock.
std::string CycleLine(const ExperienceRecord& record);

struct RunSummary {
  double distance_m = 0;  // progress along the path
  double time_s = 0;
  bool completed = false;
  std::string failure;                  // empty: none
  double failure_x = 0, failure_y = 0;  // where the failure happened (world m), with `failure`
  double energy_wh = 0;                 // energy drawn over the whole run (power model), Wh
  int cycles = 0;
  double position_accuracy = 0, energy_efficiency = 0, stability = 0;  // scores in %
};

// {"summary":{"distance_m",..,"failure":null|"..","failure_at":null|{"x","y","progress_m"},
//  "cycles",..,"energy_wh",..,"scores":{..}}}
std::string SummaryLine(const RunSummary& summary);

}  // namespace bblib::sim
