#include "query/answer_builder.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace bblib::query {
namespace {

std::string FormatRate(double rate) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", rate);
  return buffer;
}

Candidate ToCandidate(const Snapshot& snapshot, const ConfigResult& r) {
  const Slot& slot = snapshot.blocks()[r.block]->slots[r.slot];
  Candidate c;
  c.configuration = *r.name;
  c.similarity = r.similarity;
  c.state_similarity = r.state_similarity;
  c.task_similarity = r.task_similarity;
  c.evaluation = {slot.bins, snapshot.setups()[slot.setup], slot.n, slot.failures};
  return c;
}

Choice ChoiceOf(const ConfigInfo& info) {
  Choice choice;
  choice.configuration = info.spec.name;
  choice.topology = info.spec.topology;
  choice.merge_type = info.spec.merge_type;
  choice.behaviors = info.spec.behaviors;
  choice.parameters = info.parameters;
  return choice;
}

// Predicted performance and explanation from the chosen configuration's e_max.
void Describe(const Snapshot& snapshot, const PreparedQuery& query, const ConfigResult& r,
              Answer& answer) {
  const Schema& schema = snapshot.schema();
  const Slot& slot = snapshot.blocks()[r.block]->slots[r.slot];
  answer.predicted.reserve(schema.performance.size());
  answer.explain_state.reserve(query.state_features.size());
  answer.explain_task.reserve(query.task_features.size());
  for (std::size_t j = 0; j < schema.performance.size(); ++j) {
    const FeatureStats& stats = slot.stats[j];
    if (stats.empty()) continue;
    answer.predicted.push_back({j, stats.mean, stats.Std(),
                                stats.cycle_count > 0 ? stats.cycle_mean : 0.0,
                                schema.performance[j].unit});
  }
  // Contribution of each term: w (q - x)^2 / sum w, so Sim_e = 1 - sum of the contributions.
  const auto& normalized = snapshot.normalized();
  for (std::size_t a = 0; a < query.state_features.size(); ++a) {
    std::size_t f = query.state_features[a];
    double error = query.missing_error;
    if (slot.bins[f] >= 0) {
      double d = query.state_targets[a] - normalized[f][static_cast<std::size_t>(slot.bins[f])];
      error = d * d;
    }
    answer.explain_state.push_back({f, query.state_weights[a], error,
                                    query.state_weights[a] * error / query.state_weight_sum});
  }
  for (std::size_t a = 0; a < query.task_features.size(); ++a) {
    std::size_t j = query.task_features[a];
    double error = query.missing_error;
    if (!slot.stats[j].empty()) {
      double d = query.task_targets[a] - schema.performance[j].Normalize(slot.stats[j].mean);
      error = d * d;
    }
    answer.explain_task.push_back({j, query.task_weights[a], error,
                                   query.task_weights[a] * error / query.task_weight_sum});
  }
}

}  // namespace

double SeededUniform(std::uint64_t seed) {
  // splitmix64 (Steele, Lea, Flood 2014).
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

Answer BuildAnswer(const Snapshot& snapshot, const PreparedQuery& query,
                   std::vector<ConfigResult> pool) {
  const QueryRequest& request = *query.request;
  Answer answer;

  for (ConfigResult& result : pool) result.name = &snapshot.config(result.config).spec.name;
  // Step 5: rank (from name order, so the order never depends on the scan's).
  std::sort(pool.begin(), pool.end(),
            [](const ConfigResult& a, const ConfigResult& b) { return *a.name < *b.name; });
  std::stable_sort(pool.begin(), pool.end(), RanksBefore);

  // Steps 6-7: survivors of criticism; the best k within the relative threshold.
  std::vector<std::size_t> chosen;  // positions in pool
  chosen.reserve(std::min(pool.size(), static_cast<std::size_t>(request.k)));
  double best = -1;
  for (std::size_t p = 0; p < pool.size(); ++p) {
    if (pool[p].rejected) continue;
    if (best < 0) best = pool[p].similarity;
    if (chosen.size() >= static_cast<std::size_t>(request.k)) break;
    if (pool[p].similarity >= request.min_relative_similarity * best) chosen.push_back(p);
  }
  const std::size_t rejected_end = chosen.empty() ? pool.size() : chosen.back();
  for (std::size_t p = 0; p < rejected_end; ++p) {
    if (!pool[p].rejected) continue;
    // With no candidate at all, the best k rejected say why.
    if (chosen.empty() && answer.rejected.size() >= static_cast<std::size_t>(request.k)) break;
    answer.rejected.push_back({*pool[p].name, pool[p].similarity,
                               "failure rate " + FormatRate(pool[p].failure_rate) + " > " +
                                   FormatRate(request.max_failure_rate)});
  }
  answer.candidates.reserve(chosen.size());
  for (std::size_t p : chosen) answer.candidates.push_back(ToCandidate(snapshot, pool[p]));

  if (chosen.empty()) {
    if (snapshot.evaluation_count() == 0) {
      answer.reason = "the case base has no evaluations";
    } else if (pool.empty()) {
      answer.reason = "no evaluation matches the requested setups";
    } else {
      answer.reason = "every matching configuration was rejected by criticism (failure rate > " +
                      FormatRate(request.max_failure_rate) + ")";
    }
    return answer;
  }

  // Step 8: the ballpark solution.
  std::size_t pick = 0;
  const std::size_t m = chosen.size();
  if (request.ballpark == BallparkMethod::kRandom) {
    pick = std::min(m - 1, static_cast<std::size_t>(SeededUniform(request.seed) *
                                                    static_cast<double>(m)));
  } else if (request.ballpark == BallparkMethod::kWeighted) {
    double total = 0;
    for (std::size_t p : chosen) total += pool[p].similarity;
    double u = SeededUniform(request.seed);
    if (total > 0) {
      double target = u * total, cumulative = 0;
      pick = m - 1;
      for (std::size_t i = 0; i < m; ++i) {
        cumulative += pool[chosen[i]].similarity;
        if (target < cumulative) {
          pick = i;
          break;
        }
      }
    } else {
      pick = std::min(m - 1, static_cast<std::size_t>(u * static_cast<double>(m)));
    }
  }
  const ConfigResult& picked = pool[chosen[pick]];
  Choice choice = ChoiceOf(snapshot.config(picked.config));
  if (request.ballpark == BallparkMethod::kAverage) {
    // Sim-weighted mean of the parameters of the candidates sharing the first's topology and
    // parameter layout; weights Sim_c / sum Sim (equal when the sum is 0).
    const std::string& layout = snapshot.config(picked.config).layout;
    std::vector<std::size_t> group;
    double total = 0;
    for (std::size_t p : chosen) {
      if (snapshot.config(pool[p].config).layout != layout) continue;
      group.push_back(p);
      total += pool[p].similarity;
    }
    Choice average;
    average.topology = choice.topology;
    for (auto& [path, value] : choice.parameters) average.parameters[path] = 0;
    for (std::size_t p : group) {
      double w = total > 0 ? pool[p].similarity / total : 1.0 / static_cast<double>(group.size());
      for (const auto& [path, value] : snapshot.config(pool[p].config).parameters) {
        average.parameters[path] += w * value;
      }
      average.derived_from.emplace_back(*pool[p].name, w);
    }
    choice = std::move(average);
  }
  answer.choice = std::move(choice);
  answer.similarity = picked.similarity;
  Describe(snapshot, query, picked, answer);
  return answer;
}

}  // namespace bblib::query
