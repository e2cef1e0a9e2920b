#include "core/maturity_summary.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "core/maturity.h"

namespace bblib {
namespace {

bool IsReal(const std::string& setup) { return setup == "real" || setup.rfind("real:", 0) == 0; }

using EvalKey = std::tuple<std::string, std::vector<int>, std::string>;

// Per group (setup or source): counts and the distinct evaluations and contexts it touched.
struct GroupAccumulator {
  GroupCounts counts;
  std::set<EvalKey> evaluations;
  std::set<std::vector<int>> contexts;
  void Add(const EvalKey& key, bool experience, std::int64_t n, std::int64_t failures) {
    (experience ? counts.experiences : counts.aggregates) += 1;
    counts.contributions += n;
    counts.failures += failures;
    evaluations.insert(key);
    contexts.insert(std::get<1>(key));
  }
};

std::vector<GroupCounts> Finish(std::map<std::string, GroupAccumulator>& groups) {
  std::vector<GroupCounts> out;
  for (auto& [name, g] : groups) {
    g.counts.name = name;
    g.counts.evaluations = static_cast<std::int64_t>(g.evaluations.size());
    g.counts.contexts = static_cast<std::int64_t>(g.contexts.size());
    out.push_back(g.counts);
  }
  return out;
}

Confidence ComputeConfidence(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                             std::int64_t min_n) {
  Confidence c;
  c.min_n = min_n;
  c.evaluations = static_cast<std::int64_t>(evals.size());
  for (const auto& e : evals) c.low_n += e.stats.n < min_n ? 1 : 0;
  for (std::size_t j = 0; j < schema.performance.size(); ++j) {
    FeatureConfidence f;
    f.feature = schema.performance[j].name;
    f.unit = schema.performance[j].unit;
    // Standard error of an evaluation's mean: SE = std / sqrt(n), std the population std of
    // its contributions (FeatureStats::Std); undefined for n < 2, which are left out.
    std::vector<double> errors;
    for (const auto& e : evals) {
      if (j >= e.stats.features.size() || e.stats.features[j].count < 2) continue;
      const FeatureStats& s = e.stats.features[j];
      errors.push_back(s.Std() / std::sqrt(static_cast<double>(s.count)));
    }
    f.count = static_cast<std::int64_t>(errors.size());
    if (!errors.empty()) {
      std::sort(errors.begin(), errors.end());
      double sum = 0;
      for (double v : errors) sum += v;
      f.mean_se = sum / static_cast<double>(errors.size());
      f.median_se = Quantile(errors, 0.5);
      f.max_se = errors.back();
    }
    c.features.push_back(f);
  }
  return c;
}

// Action gaps (docs/maturity.md): direction d on action feature f with sign s (+1 or -1) is
// achieved by an evaluation whose mean m satisfies s * m >= fraction * s * bound, where bound is
// f.max for s = +1 and f.min for s = -1; the side is in range when s * bound > 0.
std::vector<ActionGap> ComputeGaps(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                                   double fraction) {
  struct Direction {
    const char* name;
    const char* feature;
    int sign;
  };
  const Direction directions[] = {
      {"forward", "velocity_x", +1},       {"backward", "velocity_x", -1},
      {"sideways_left", "velocity_y", +1}, {"sideways_right", "velocity_y", -1},
      {"turn_left", "turn_rate", +1},      {"turn_right", "turn_rate", -1},
  };
  std::vector<ActionGap> out;
  for (const auto& d : directions) {
    ActionGap gap;
    gap.direction = d.name;
    gap.feature = d.feature;
    int index = schema.FindPerformance(d.feature);
    gap.known = index >= 0 && schema.performance[static_cast<std::size_t>(index)].kind ==
                                  PerformanceKind::kAction;
    if (!gap.known) {
      out.push_back(gap);
      continue;
    }
    auto j = static_cast<std::size_t>(index);
    const PerformanceFeature& f = schema.performance[j];
    double bound = d.sign > 0 ? f.max : f.min;
    gap.in_range = d.sign * bound > 0;
    gap.threshold = fraction * bound;
    std::set<std::string> configurations;
    for (const auto& e : evals) {
      if (j >= e.stats.features.size() || e.stats.features[j].count == 0) continue;
      double m = e.stats.features[j].mean;
      if (!gap.has_extreme || d.sign * m > d.sign * gap.extreme) gap.extreme = m;
      gap.has_extreme = true;
      if (gap.in_range && d.sign * m >= d.sign * gap.threshold) {
        configurations.insert(e.configuration);
      }
    }
    gap.configurations = static_cast<std::int64_t>(configurations.size());
    for (const auto& name : configurations) {
      if (gap.examples.size() == 3) break;
      gap.examples.push_back(name);
    }
    out.push_back(gap);
  }
  return out;
}

}  // namespace

CaseBaseContent FilterContent(const CaseBaseContent& content, const MaturityFilter& filter) {
  CaseBaseContent out;
  out.schema = content.schema;
  out.behaviors = content.behaviors;
  out.configurations = content.configurations;
  auto pass = [&](const std::string& setup, const std::string& source) {
    return (filter.setup.empty() || SetupMatches(filter.setup, setup)) &&
           (filter.source.empty() || filter.source == source);
  };
  for (const auto& e : content.experiences) {
    if (pass(e.setup, e.source)) out.experiences.push_back(e);
  }
  for (const auto& a : content.aggregates) {
    if (pass(a.setup, a.source)) out.aggregates.push_back(a);
  }
  return out;
}

std::vector<EvaluationRecord> PoolEvaluations(const CaseBaseContent& content) {
  std::map<EvalKey, EvaluationRecord> pooled;
  auto add = [&](const std::string& configuration, const Context& context, const std::string& setup,
                 const EvaluationStats& stats) {
    auto [it, fresh] = pooled.try_emplace(EvalKey{configuration, context.bins, setup});
    EvaluationRecord& r = it->second;
    if (fresh) {
      r.configuration = configuration;
      r.context = context;
      r.setup = setup;
      r.stats = stats;
    } else {
      r.stats = EvaluationStats::Merge(r.stats, stats);
    }
  };
  for (const auto& e : content.experiences) {
    add(e.configuration, Context::Discretize(content.schema, e.state), e.setup, e.ToStats());
  }
  for (const auto& a : content.aggregates) add(a.configuration, a.context, a.setup, a.stats);
  std::vector<EvaluationRecord> out;
  out.reserve(pooled.size());
  for (auto& [key, record] : pooled) out.push_back(std::move(record));
  return out;
}

MaturitySummary ComputeSummary(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                               const CaseBaseContent* content, const SummaryOptions& options) {
  MaturitySummary out;
  // Counts per setup and per source.
  std::map<std::string, GroupAccumulator> setups, sources;
  if (content != nullptr) {
    for (const auto& e : content->experiences) {
      EvalKey key{e.configuration, Context::Discretize(schema, e.state).bins, e.setup};
      std::int64_t failed = e.outcome == Outcome::kFailure ? 1 : 0;
      setups[e.setup].Add(key, true, 1, failed);
      sources[e.source].Add(key, true, 1, failed);
    }
    for (const auto& a : content->aggregates) {
      EvalKey key{a.configuration, a.context.bins, a.setup};
      setups[a.setup].Add(key, false, a.stats.n, a.stats.failures);
      sources[a.source].Add(key, false, a.stats.n, a.stats.failures);
    }
  } else {
    for (const auto& e : evals) {
      // Without the contributions, experiences and aggregates cannot be told apart: only the
      // contributions (n) are counted.
      auto& g = setups[e.setup];
      g.Add(EvalKey{e.configuration, e.context.bins, e.setup}, true, e.stats.n, e.stats.failures);
      g.counts.experiences -= 1;
    }
  }
  out.setups = Finish(setups);
  out.sources = Finish(sources);
  out.confidence = ComputeConfidence(schema, evals, options.min_n);
  // Contexts: sim-only share and the most visited ones.
  std::map<std::vector<int>, VisitedContext> contexts;
  std::map<std::vector<int>, std::set<std::string>> configurations;
  for (const auto& e : evals) {
    VisitedContext& v = contexts[e.context.bins];
    v.bins = e.context.bins;
    v.contributions += e.stats.n;
    v.evaluations += 1;
    v.real = v.real || IsReal(e.setup);
    configurations[e.context.bins].insert(e.configuration);
  }
  std::vector<VisitedContext> ranked;
  for (auto& [bins, v] : contexts) {
    out.sim.contexts += 1;
    (v.real ? out.sim.with_real : out.sim.sim_only) += 1;
    v.configurations = static_cast<std::int64_t>(configurations[bins].size());
    Context c;
    c.bins = bins;
    v.key = c.Key(schema);
    ranked.push_back(v);
  }
  // Most contributions first; ties by the context's bins (deterministic).
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.contributions > b.contributions; });
  if (ranked.size() > options.top_contexts) ranked.resize(options.top_contexts);
  out.top_contexts = std::move(ranked);
  out.gaps = ComputeGaps(schema, evals, options.gap_fraction);
  return out;
}

StatsReport BuildStatsReport(const Schema& schema, const Counts& counts,
                             const CaseBaseContent* content,
                             std::vector<EvaluationRecord> evaluations,
                             const MaturityFilter& filter, const SummaryOptions& options,
                             std::size_t growth_points) {
  StatsReport r;
  r.schema = schema;
  r.counts = counts;
  r.filter = filter;
  CaseBaseContent filtered;
  if (content != nullptr) filtered = FilterContent(*content, filter);
  r.evaluations = content != nullptr && !filter.source.empty() ? PoolEvaluations(filtered)
                                                               : std::move(evaluations);
  r.maturity = ComputeMaturity(schema, r.evaluations);
  r.summary =
      ComputeSummary(schema, r.evaluations, content != nullptr ? &filtered : nullptr, options);
  if (content != nullptr) r.growth = ComputeGrowth(filtered, growth_points);
  // The selection's sizes.
  r.selection.behaviors = counts.behaviors;
  std::set<std::string> configurations;
  for (const auto& e : r.evaluations) {
    configurations.insert(e.configuration);
    r.selection.failures += e.stats.failures;
  }
  r.selection.configurations = static_cast<std::int64_t>(configurations.size());
  r.selection.contexts = r.summary.sim.contexts;
  r.selection.evaluations = static_cast<std::int64_t>(r.evaluations.size());
  if (content != nullptr) {
    r.selection.experiences = static_cast<std::int64_t>(filtered.experiences.size());
    r.selection.aggregates = static_cast<std::int64_t>(filtered.aggregates.size());
  } else {
    for (const auto& g : r.summary.setups) r.selection.experiences += g.contributions;
  }
  return r;
}

}  // namespace bblib
