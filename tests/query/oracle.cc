#include "oracle.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace bblib::testing {
namespace {

using Real = long double;

Real Clamp01(Real x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

bool Matches(const std::string& filter, const std::string& setup) {
  return setup == filter || (setup.size() > filter.size() && setup.rfind(filter + ":", 0) == 0);
}

Real StateValue(const StateFeature& f, int bin) {
  Real center = static_cast<Real>(f.min) + static_cast<Real>(bin) * static_cast<Real>(f.step);
  center = std::min<Real>(std::max<Real>(center, f.min), f.max);
  return Clamp01((center - f.min) / (static_cast<Real>(f.max) - f.min));
}

std::map<std::string, double> Resolve(const ConfigurationSpec& spec,
                                      const std::vector<Behavior>& behaviors) {
  std::map<std::string, double> out;
  std::map<std::string, Real> wsum, wvsum, vsum, count, best;
  for (const auto& [name, weight] : spec.behaviors) {
    const Behavior* behavior = nullptr;
    for (const auto& b : behaviors) {
      if (b.name == name) behavior = &b;
    }
    if (!behavior || behavior->kind != BehaviorKind::kParameter) continue;
    for (const auto& [path, value] : behavior->parameters) {
      wsum[path] += weight;
      wvsum[path] += static_cast<Real>(weight) * value;
      vsum[path] += value;
      count[path] += 1;
      if (spec.merge_type != "weighted" && (!best.count(path) || weight > best[path])) {
        best[path] = weight;
        out[path] = value;
      }
    }
  }
  if (spec.merge_type == "weighted") {
    for (const auto& [path, w] : wsum) {
      out[path] = static_cast<double>(w > 0 ? wvsum[path] / w : vsum[path] / count[path]);
    }
  }
  return out;
}

double Draw(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) / 9007199254740992.0;
}

}  // namespace

bool Ambiguous(const OracleEntry& a, const OracleEntry& b) {
  return std::fabs(static_cast<double>(a.similarity - b.similarity)) <= 1e-9 + 1e-12 &&
         std::fabs(static_cast<double>(a.state_similarity - b.state_similarity)) <= 1e-12;
}

OracleResult OracleRetrieve(const Schema& schema,
                            const std::vector<ConfigurationSpec>& configurations,
                            const std::vector<Behavior>& behaviors,
                            const std::vector<EvaluationRecord>& evaluations,
                            const QueryRequest& q) {
  const Real miss = q.missing == MissingPolicy::kSafe ? 1 : 0;
  auto bin_of = [](const EvaluationRecord& e, std::size_t f) {
    return f < e.context.bins.size() ? e.context.bins[f] : -1;
  };
  auto is_real = [](const std::string& s) { return Matches("real", s); };
  auto is_sim = [](const std::string& s) { return Matches("sim", s); };
  auto admitted = [&](const EvaluationRecord& e) {
    if (q.setups.empty()) return true;
    for (const auto& s : q.setups) {
      if (Matches(s, e.setup)) return true;
    }
    return false;
  };
  auto full_bins = [&](const EvaluationRecord& e) {
    std::vector<int> bins;
    for (std::size_t f = 0; f < schema.state.size(); ++f) bins.push_back(bin_of(e, f));
    return bins;
  };

  // Eq. 1 for one evaluation.
  auto state_sim = [&](const EvaluationRecord& e) {
    Real num = 0, den = 0;
    for (const auto& t : q.state) {
      if (t.weight == 0) continue;
      const auto& f = schema.state[t.feature];
      Real qhat = Clamp01((static_cast<Real>(t.value) - f.min) / (static_cast<Real>(f.max) - f.min));
      int bin = bin_of(e, t.feature);
      Real err = bin < 0 ? miss : (qhat - StateValue(f, bin)) * (qhat - StateValue(f, bin));
      num += t.weight * err;
      den += t.weight;
    }
    return den == 0 ? Real(1) : 1 - num / den;
  };
  // Eq. 4 on one evaluation's means.
  auto task_err = [&](const EvaluationRecord& e, const TaskTerm& t) {
    const auto& f = schema.performance[t.feature];
    Real target = t.value ? Clamp01((static_cast<Real>(*t.value) - f.min) / (static_cast<Real>(f.max) - f.min))
                          : (f.optimum == Optimum::kMax ? 1 : 0);
    bool has = t.feature < e.stats.features.size() && e.stats.features[t.feature].count > 0;
    if (!has) return miss;
    Real p = Clamp01((static_cast<Real>(e.stats.features[t.feature].mean) - f.min) /
                     (static_cast<Real>(f.max) - f.min));
    return (target - p) * (target - p);
  };
  auto task_sim = [&](const EvaluationRecord& e) {
    Real num = 0, den = 0;
    for (const auto& t : q.task) {
      if (t.weight == 0) continue;
      num += t.weight * task_err(e, t);
      den += t.weight;
    }
    return den == 0 ? Real(1) : 1 - num / den;
  };

  OracleResult result;
  for (const auto& spec : configurations) {
    // Step 1: admitted evaluations of this configuration, prefer_real.
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      if (evaluations[i].configuration == spec.name && admitted(evaluations[i])) mine.push_back(i);
    }
    std::vector<std::size_t> kept;
    for (std::size_t i : mine) {
      bool drop = false;
      if (q.prefer_real && is_sim(evaluations[i].setup)) {
        for (std::size_t j : mine) {
          if (is_real(evaluations[j].setup) && full_bins(evaluations[j]) == full_bins(evaluations[i])) drop = true;
        }
      }
      if (!drop) kept.push_back(i);
    }
    if (kept.empty()) continue;
    // Steps 2-3.
    Real best = -1;
    for (std::size_t i : kept) best = std::max(best, state_sim(evaluations[i]));
    std::size_t e_max = evaluations.size();
    for (std::size_t i : kept) {
      if (state_sim(evaluations[i]) < best - 1e-6L) continue;
      if (e_max == evaluations.size()) {
        e_max = i;
        continue;
      }
      const auto& a = evaluations[i];
      const auto& b = evaluations[e_max];
      if (a.stats.n != b.stats.n) {
        if (a.stats.n > b.stats.n) e_max = i;
      } else if (full_bins(a) != full_bins(b)) {
        if (full_bins(a) < full_bins(b)) e_max = i;
      } else if (a.setup < b.setup) {
        e_max = i;
      }
    }
    // Steps 4-6.
    OracleEntry entry;
    entry.configuration = spec.name;
    entry.state_similarity = best;
    entry.task_similarity = task_sim(evaluations[e_max]);
    entry.similarity = entry.state_similarity * entry.task_similarity;
    entry.e_max = e_max;
    const auto& em = evaluations[e_max];
    Real rate = em.stats.n > 0 ? static_cast<Real>(em.stats.failures) / em.stats.n : 0;
    entry.rejected = q.criticize && rate > static_cast<Real>(q.max_failure_rate);
    result.ranked.push_back(entry);
  }
  std::sort(result.ranked.begin(), result.ranked.end(),
            [](const OracleEntry& a, const OracleEntry& b) { return a.configuration < b.configuration; });
  std::stable_sort(result.ranked.begin(), result.ranked.end(), [](const OracleEntry& a, const OracleEntry& b) {
    if (std::fabs(static_cast<double>(a.similarity - b.similarity)) > 1e-9) return a.similarity > b.similarity;
    if (a.state_similarity != b.state_similarity) return a.state_similarity > b.state_similarity;
    return a.configuration < b.configuration;
  });

  // Step 7: k-NN over the survivors.
  Answer& answer = result.answer;
  std::vector<std::size_t> chosen;
  Real sim_best = -1;
  for (std::size_t p = 0; p < result.ranked.size(); ++p) {
    const auto& e = result.ranked[p];
    if (e.rejected) continue;
    if (sim_best < 0) sim_best = e.similarity;
    if (static_cast<int>(chosen.size()) < q.k && e.similarity >= q.min_relative_similarity * sim_best) {
      chosen.push_back(p);
    }
  }
  std::size_t last = chosen.empty() ? result.ranked.size() : chosen.back();
  auto rate_text = [](Real r) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.2f", static_cast<double>(r));
    return std::string(b);
  };
  for (std::size_t p = 0; p < last; ++p) {
    const auto& e = result.ranked[p];
    if (!e.rejected) continue;
    if (chosen.empty() && static_cast<int>(answer.rejected.size()) >= q.k) break;
    const auto& em = evaluations[e.e_max];
    answer.rejected.push_back({e.configuration, static_cast<double>(e.similarity),
                               "failure rate " + rate_text(static_cast<Real>(em.stats.failures) / em.stats.n) +
                                   " > " + rate_text(q.max_failure_rate)});
  }
  for (std::size_t p : chosen) {
    const auto& e = result.ranked[p];
    const auto& em = evaluations[e.e_max];
    answer.candidates.push_back({e.configuration, static_cast<double>(e.similarity),
                                 static_cast<double>(e.state_similarity),
                                 static_cast<double>(e.task_similarity),
                                 {full_bins(em), em.setup, em.stats.n, em.stats.failures}});
  }
  if (chosen.empty()) {
    answer.reason = "none";
    return result;
  }

  // Step 8: ballpark.
  std::size_t pick = 0;
  double u = Draw(q.seed);
  if (q.ballpark == BallparkMethod::kRandom) {
    pick = std::min(chosen.size() - 1, static_cast<std::size_t>(u * static_cast<double>(chosen.size())));
  } else if (q.ballpark == BallparkMethod::kWeighted) {
    Real total = 0;
    for (std::size_t p : chosen) total += result.ranked[p].similarity;
    if (total > 0) {
      Real acc = 0;
      pick = chosen.size() - 1;
      for (std::size_t i = 0; i < chosen.size(); ++i) {
        acc += result.ranked[chosen[i]].similarity;
        if (u * total < acc) {
          pick = i;
          break;
        }
      }
    } else {
      pick = std::min(chosen.size() - 1, static_cast<std::size_t>(u * static_cast<double>(chosen.size())));
    }
  }
  const auto& picked = result.ranked[chosen[pick]];
  const ConfigurationSpec* spec = nullptr;
  for (const auto& c : configurations) {
    if (c.name == picked.configuration) spec = &c;
  }
  Choice choice;
  choice.configuration = spec->name;
  choice.topology = spec->topology;
  choice.merge_type = spec->merge_type;
  choice.behaviors = spec->behaviors;
  choice.parameters = Resolve(*spec, behaviors);
  if (q.ballpark == BallparkMethod::kAverage) {
    auto layout = [&](const ConfigurationSpec& c) {
      std::vector<std::string> keys;
      for (const auto& [k, v] : Resolve(c, behaviors)) keys.push_back(k);
      return std::make_pair(c.topology, keys);
    };
    Choice average;
    average.topology = spec->topology;
    std::vector<std::pair<const ConfigurationSpec*, Real>> group;
    Real total = 0;
    for (std::size_t p : chosen) {
      for (const auto& c : configurations) {
        if (c.name == result.ranked[p].configuration && layout(c) == layout(*spec)) {
          group.emplace_back(&c, result.ranked[p].similarity);
          total += result.ranked[p].similarity;
        }
      }
    }
    std::map<std::string, Real> sums;
    for (const auto& [c, sim] : group) {
      Real w = total > 0 ? sim / total : Real(1) / group.size();
      for (const auto& [path, v] : Resolve(*c, behaviors)) sums[path] += w * v;
      average.derived_from.emplace_back(c->name, static_cast<double>(w));
    }
    for (const auto& [path, v] : sums) average.parameters[path] = static_cast<double>(v);
    choice = average;
  }
  answer.choice = choice;
  answer.similarity = static_cast<double>(picked.similarity);

  // Step 9: predicted and explain from the picked configuration's e_max.
  const auto& em = evaluations[picked.e_max];
  for (std::size_t j = 0; j < schema.performance.size(); ++j) {
    if (j >= em.stats.features.size() || em.stats.features[j].count == 0) continue;
    const auto& s = em.stats.features[j];
    answer.predicted.push_back({j, s.mean, static_cast<double>(std::sqrt(static_cast<Real>(s.m2) / s.count)),
                                s.cycle_count > 0 ? s.cycle_mean : 0.0, schema.performance[j].unit});
  }
  Real state_den = 0, task_den = 0;
  for (const auto& t : q.state) state_den += t.weight;
  for (const auto& t : q.task) task_den += t.weight;
  std::vector<ExplainTerm> state_terms, task_terms;
  for (const auto& t : q.state) {
    if (t.weight == 0) continue;
    const auto& f = schema.state[t.feature];
    Real qhat = Clamp01((static_cast<Real>(t.value) - f.min) / (static_cast<Real>(f.max) - f.min));
    int bin = bin_of(em, t.feature);
    Real err = bin < 0 ? miss : (qhat - StateValue(f, bin)) * (qhat - StateValue(f, bin));
    state_terms.push_back({t.feature, t.weight, static_cast<double>(err),
                           static_cast<double>(t.weight * err / state_den)});
  }
  for (const auto& t : q.task) {
    if (t.weight == 0) continue;
    Real err = task_err(em, t);
    task_terms.push_back({t.feature, t.weight, static_cast<double>(err),
                          static_cast<double>(t.weight * err / task_den)});
  }
  answer.explain_state = state_terms;
  answer.explain_task = task_terms;
  return result;
}

}  // namespace bblib::testing
