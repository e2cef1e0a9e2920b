#include "evolution/library_writer.h"

#include <algorithm>

namespace bblib::evolution {

Schema EvolutionSchema() {
  Schema s;
  s.name = kEvolutionCaseBase;
  s.state = {{"regime", "", 1, 4, 1, 1, {}},
             {"sensor_set", "", 0, 9, 1, 1, {}},
             {"start_distance", "m", 0, 10, 0.5, 1, {}}};
  auto action = [](const char* name, const char* unit, double lo, double hi) {
    PerformanceFeature f;
    f.name = name;
    f.unit = unit;
    f.min = lo;
    f.max = hi;
    f.kind = PerformanceKind::kAction;
    return f;
  };
  s.performance = {action("adaptation_rate", "m", 0, 10), action("distance_gained", "m", 0, 10),
                   action("specialization", "", 0, 1), action("generations", "", 0, 1e7)};
  return s;
}

Status EnsureEvolutionCaseBase(client::Client* client) {
  auto known = client->GetCaseBase(kEvolutionCaseBase);
  if (known.ok()) return Status::Ok();
  if (known.status().code() != StatusCode::kNotFound) return known.status();
  Status created = client->CreateCaseBase(EvolutionSchema());
  if (created.ok() || created.code() == StatusCode::kConflict) return Status::Ok();
  return created.Prefixed("creating case base evolution");
}

Result<StoredRun> StoreRun(client::Client* client, const TaskSetup& task, std::uint64_t seed,
                           const ShapingResult& run) {
  auto schema = client->GetCaseBase(kEvolutionCaseBase);
  if (!schema.ok()) return schema.status().Prefixed("case base evolution");
  Behavior graph;
  graph.kind = BehaviorKind::kGraph;
  graph.graph = BuildCtrnnGraph(run.best, task.SensorNames(), task.step);
  const std::string hash = graph.Hash();
  const std::string name = "ctrnn_" + task.Label() + "_s" + std::to_string(seed) + "_" +
                           hash.substr(0, 8);
  graph.name = name;
  Behavior genome;
  genome.kind = BehaviorKind::kParameter;
  genome.name = name + ".genome";
  genome.parameters = GenomeParameters(run.best, task.SensorNames());
  for (const Behavior* b : {&graph, &genome}) {
    auto put = client->PutBehavior(kEvolutionCaseBase, *b);
    if (!put.ok()) return put.status().Prefixed("storing behavior " + b->name);
  }
  ConfigurationSpec config;
  config.name = name;
  config.topology = name;
  config.behaviors = {{genome.name, 1.0}};
  auto put = client->PutConfiguration(kEvolutionCaseBase, config);
  if (!put.ok()) return put.status().Prefixed("storing configuration " + name);

  Experience e;
  e.experience_id = name + "_run";
  e.configuration = name;
  e.setup = kEvolutionSetup;
  e.source = "evolve_" + task.Label();
  e.outcome = run.last_success_distance >= 0 ? Outcome::kOk : Outcome::kFailure;
  const double sensor_set = task.experiment == 0 ? 0 : task.experiment - 'a' + 1;
  e.state = {static_cast<double>(task.regime), sensor_set, task.start_distance};
  auto value = [](double v, double hi) { return PerformanceValue{std::clamp(v, 0.0, hi), kAbsent}; };
  e.performance = {value(run.final_distance, 10),
                   value(run.final_distance - run.start_distance, 10),
                   value(run.specialization, 1),
                   value(static_cast<double>(run.generations), 1e7)};
  auto recorded = client->RecordExperiences(kEvolutionCaseBase, *schema, {e});
  if (!recorded.ok()) return recorded.status().Prefixed("recording the evaluation of " + name);
  return StoredRun{name, hash};
}

}  // namespace bblib::evolution
