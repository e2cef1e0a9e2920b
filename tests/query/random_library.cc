#include "random_library.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <tuple>

namespace bblib::testing {
namespace {

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int Int(std::mt19937_64& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
bool Chance(std::mt19937_64& rng, double p) { return Uniform(rng, 0, 1) < p; }

}  // namespace

RandomLibrary MakeRandomLibrary(std::uint64_t seed, const RandomLibraryOptions& options) {
  std::mt19937_64 rng(seed);
  RandomLibrary lib;
  lib.schema = ReferenceHexapodSchema();
  if (options.coarse) {
    for (auto& feature : lib.schema.state) feature.step = (feature.max - feature.min) / 4;
  }

  // Behaviors: parameter behaviors in two layouts, and two graph topologies.
  const char* paths[] = {"walking_speed.SpeedX", "posture.BodyHeight", "walking_speed.LiftTime"};
  for (int b = 0; b < 8; ++b) {
    Behavior behavior;
    behavior.name = "pattern" + std::to_string(b);
    int count = b % 2 == 0 ? 2 : 3;
    for (int p = 0; p < count; ++p) behavior.parameters[paths[p]] = std::round(Uniform(rng, 0, 200));
    lib.behaviors.push_back(behavior);
  }
  for (int t = 0; t < 2; ++t) {
    Behavior topology;
    topology.name = "topology" + std::to_string(t);
    topology.kind = BehaviorKind::kGraph;
    lib.behaviors.push_back(topology);
  }

  const char* setups[] = {"real", "sim", "sim:ode", "real:lab", "simulated"};
  for (int c = 0; c < options.configurations; ++c) {
    ConfigurationSpec spec;
    char name[32];
    std::snprintf(name, sizeof(name), "config%03d", c);
    spec.name = name;
    int topology = Int(rng, -1, 1);
    if (topology >= 0) spec.topology = "topology" + std::to_string(topology);
    int first = Int(rng, 0, 7);
    spec.behaviors.emplace_back("pattern" + std::to_string(first), Int(rng, 0, 3));
    if (Chance(rng, 0.3)) {
      spec.behaviors.emplace_back("pattern" + std::to_string((first + 2) % 8), Int(rng, 0, 3));
    }
    spec.merge_type = Chance(rng, 0.5) ? "wta" : "weighted";
    lib.configurations.push_back(spec);

    // Evaluations: distinct (context, setup), some twins of a context in another setup.
    std::set<std::tuple<std::vector<int>, std::string>> seen;
    int count = Int(rng, 1, options.max_evaluations_per_configuration);
    std::vector<int> previous;
    for (int e = 0; e < count; ++e) {
      EvaluationRecord record;
      record.configuration = spec.name;
      record.setup = setups[Int(rng, 0, 4)];
      if (!previous.empty() && Chance(rng, 0.35)) {
        record.context.bins = previous;
      } else {
        for (const auto& feature : lib.schema.state) {
          record.context.bins.push_back(Chance(rng, options.missing_rate) ? Context::kMissing
                                                                           : Int(rng, 0, feature.MaxBin()));
        }
      }
      if (!seen.insert({record.context.bins, record.setup}).second) continue;
      previous = record.context.bins;
      record.stats.n = Int(rng, 1, 40);
      double p = Uniform(rng, 0, 2 * options.failure_rate);
      record.stats.failures = std::binomial_distribution<std::int64_t>(record.stats.n, std::min(p, 1.0))(rng);
      for (const auto& feature : lib.schema.performance) {
        FeatureStats stats;
        if (!Chance(rng, options.missing_rate)) {
          double span = feature.max - feature.min;
          double mean = options.coarse ? feature.min + span * Int(rng, 0, 4) / 4.0
                                       : Uniform(rng, feature.min - 0.1 * span, feature.max + 0.1 * span);
          double std = Uniform(rng, 0, 0.1 * span);
          stats = FeatureStats::FromAggregate(record.stats.n, mean, std, Uniform(rng, 0, 0.05 * span));
        }
        record.stats.features.push_back(stats);
      }
      lib.evaluations.push_back(record);
    }
  }
  std::shuffle(lib.evaluations.begin(), lib.evaluations.end(), rng);
  return lib;
}

QueryRequest MakeRandomQuery(std::uint64_t seed, const Schema& schema) {
  std::mt19937_64 rng(seed * 7919 + 17);
  QueryRequest q;
  for (std::size_t f = 0; f < schema.state.size(); ++f) {
    if (Chance(rng, 0.2)) continue;
    const auto& feature = schema.state[f];
    double span = feature.max - feature.min;
    double weight = Chance(rng, 0.15) ? 0.0 : Uniform(rng, 0, 2);
    q.state.push_back({f, Uniform(rng, feature.min - 0.1 * span, feature.max + 0.1 * span), weight});
  }
  for (std::size_t j = 0; j < schema.performance.size(); ++j) {
    if (Chance(rng, 0.4)) continue;
    const auto& feature = schema.performance[j];
    TaskTerm term{j, std::nullopt, Chance(rng, 0.1) ? 0.0 : Uniform(rng, 0, 1)};
    if (feature.kind == PerformanceKind::kAction || Chance(rng, 0.5)) {
      term.value = Uniform(rng, feature.min, feature.max);
    }
    q.task.push_back(term);
  }
  std::shuffle(q.state.begin(), q.state.end(), rng);
  int setups = Int(rng, 0, 3);
  if (setups == 1) q.setups = {"sim"};
  if (setups == 2) q.setups = {"real"};
  if (setups == 3) q.setups = {"sim", "real:lab"};
  q.prefer_real = Chance(rng, 0.6);
  q.k = Int(rng, 1, 8);
  q.min_relative_similarity = Chance(rng, 0.5) ? 0.0 : Uniform(rng, 0.97, 1.0);
  q.missing = Chance(rng, 0.5) ? MissingPolicy::kSafe : MissingPolicy::kCurious;
  q.criticize = Chance(rng, 0.7);
  q.max_failure_rate = Chance(rng, 0.5) ? 0.2 : Uniform(rng, 0, 0.5);
  q.ballpark = static_cast<BallparkMethod>(Int(rng, 0, 3));
  q.seed = rng();
  return q;
}

}  // namespace bblib::testing
