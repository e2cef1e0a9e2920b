// The maturity summary of a case base beyond histograms and box plots (SPEC section 6, issue 6):
// counts per setup and per source, confidence of the evaluations, the share of contexts known
// only from simulation, action gaps, and the most visited contexts. Also the filters by setup
// and source: a filtered view of a case base's contributions and the evaluations pooled from
// them. The rules are documented in docs/maturity.md. Pure functions, thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/counts.h"
#include "core/evaluation.h"
#include "core/growth.h"
#include "core/library.h"
#include "core/maturity.h"
#include "core/schema.h"

namespace bblib {

struct MaturityFilter {
  std::string setup;   // empty: all; else SetupMatches(setup, contribution setup)
  std::string source;  // empty: all; else exactly this source
  bool empty() const { return setup.empty() && source.empty(); }
};

struct SummaryOptions {
  std::int64_t min_n = 5;         // evaluations with n below it have low confidence
  std::size_t top_contexts = 10;  // most visited contexts listed
  // An evaluation moves in a direction when its action mean lies beyond this fraction of the
  // feature's range on that side (docs/maturity.md, "Action gaps").
  double gap_fraction = 0.1;
};

// Counts of one setup or one source.
struct GroupCounts {
  std::string name;
  std::int64_t experiences = 0;    // experience entries
  std::int64_t aggregates = 0;     // imported aggregate entries
  std::int64_t contributions = 0;  // experiences + the aggregates' n
  std::int64_t failures = 0;       // failed contributions
  std::int64_t evaluations = 0;    // distinct evaluations contributed to
  std::int64_t contexts = 0;       // distinct contexts contributed to
};

struct FeatureConfidence {
  std::string feature;
  std::string unit;
  std::int64_t count = 0;  // evaluations with at least two contributions of the feature
  double mean_se = 0, median_se = 0, max_se = 0;  // of std / sqrt(n) over those
};

struct Confidence {
  std::int64_t min_n = 0;
  std::int64_t evaluations = 0;
  std::int64_t low_n = 0;                   // evaluations with n < min_n
  std::vector<FeatureConfidence> features;  // action and meta features, schema order
};

struct SimShare {
  std::int64_t contexts = 0;   // distinct contexts of the evaluations
  std::int64_t sim_only = 0;   // with sim evaluations only (setup sim or sim:*)
  std::int64_t with_real = 0;  // with at least one real evaluation
  double share() const {
    return contexts > 0 ? static_cast<double>(sim_only) / static_cast<double>(contexts) : 0;
  }
};

// One direction of motion and whether some configuration achieves it.
struct ActionGap {
  std::string direction;  // forward, backward, sideways_left, sideways_right, turn_left, turn_right
  std::string feature;    // the action feature that decides it
  bool known = false;     // the schema has the feature
  bool in_range = false;  // the feature's range reaches that side of zero
  double threshold = 0;   // the mean must be >= (positive side) or <= (negative side) it
  std::int64_t configurations = 0;    // configurations with an evaluation beyond the threshold
  std::vector<std::string> examples;  // up to three of them, by name
  bool has_extreme = false;
  double extreme = 0;  // the mean furthest on that side among all evaluations
  // A gap: the schema allows the direction, yet no configuration moves that way.
  bool gap() const { return known && in_range && configurations == 0; }
};

struct VisitedContext {
  std::string key;  // Context::Key
  std::vector<int> bins;
  std::int64_t contributions = 0;
  std::int64_t evaluations = 0;
  std::int64_t configurations = 0;
  bool real = false;  // has a real evaluation
};

struct MaturitySummary {
  std::vector<GroupCounts> setups;   // by setup name; from the contributions when given
  std::vector<GroupCounts> sources;  // by source name; empty without contributions
  Confidence confidence;
  SimShare sim;
  std::vector<ActionGap> gaps;
  std::vector<VisitedContext> top_contexts;
};

// The contributions of `content` that pass the filter (schema, behaviors and configurations
// kept as they are).
CaseBaseContent FilterContent(const CaseBaseContent& content, const MaturityFilter& filter);

// Evaluations pooled from contributions (experiences discretized by the schema, aggregates as
// they are), keyed by (configuration, context, setup) and sorted by that key. Equal to the
// store's evaluations of the same contributions up to floating-point rounding; the
// configuration_hash is left empty.
std::vector<EvaluationRecord> PoolEvaluations(const CaseBaseContent& content);

// `content` may be null (a server's evaluations only): then the per-setup counts come from the
// evaluations (experiences = contributions = n) and there are no per-source counts.
MaturitySummary ComputeSummary(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                               const CaseBaseContent* content, const SummaryOptions& options);

// Everything `GET .../stats` and `bblib stats` show for one case base and filter.
struct StatsReport {
  Schema schema;
  Counts counts;  // the whole case base
  MaturityFilter filter;
  Counts selection;  // the filtered part (behaviors: of the whole case base)
  std::vector<EvaluationRecord> evaluations;  // the filtered evaluations
  Maturity maturity;
  MaturitySummary summary;
  std::vector<GrowthPoint> growth;  // empty without contributions
};

// `evaluations`: the store's evaluations of filter.setup; they are used unless a source filter
// is given and `content` (the whole case base, or null) is there to pool them from.
StatsReport BuildStatsReport(const Schema& schema, const Counts& counts,
                             const CaseBaseContent* content,
                             std::vector<EvaluationRecord> evaluations,
                             const MaturityFilter& filter, const SummaryOptions& options,
                             std::size_t growth_points = 60);

}  // namespace bblib
