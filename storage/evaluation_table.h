// Contexts and evaluations in the database (tables contexts, context_bins, evaluations,
// evaluation_stats), and the recomputation of an evaluation from its contributions. An
// evaluation is the fold of its contributions in contribution-id order: experiences by
// FeatureStats::Add / AddCycleStd (SPEC section 2), aggregates by EvaluationStats::Merge (Chan),
// which is also how recording and merging update it, so a recomputed evaluation equals one
// that never had the removed contributions, bit for bit. Functions over a borrowed connection;
// the caller holds the transaction. Thread-compatible.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>

#include "core/context.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/stats.h"
#include "storage/casebase_table.h"
#include "storage/sqlite_connection.h"

namespace bblib {

struct EvaluationKey {
  std::int64_t configuration_id = 0;
  std::int64_t context_id = 0;
  std::string setup;
  bool operator<(const EvaluationKey& o) const {
    return std::tie(configuration_id, context_id, setup) <
           std::tie(o.configuration_id, o.context_id, o.setup);
  }
};

// Adds one experience's values to `stats` (n, failures, per feature Add and AddCycleStd).
// `performance` holds (mean, std) per schema feature, NaN where absent.
void AddExperienceValues(bool failure, const std::vector<std::pair<double, double>>& performance,
                         EvaluationStats* stats);
// The same for an experience's own values (the recording path, without a copy).
void AddExperienceValues(bool failure, const std::vector<PerformanceValue>& performance,
                         EvaluationStats* stats);

// The context row of `context` (by Context::Key), created when new (`*created` set).
Result<std::int64_t> FindOrCreateContext(Connection* connection, const CaseBaseInfo& casebase,
                                         const Context& context, bool* created);
Result<Context> LoadContext(Connection* connection, const CaseBaseInfo& casebase,
                            std::int64_t context_id);

// The evaluation of `key` (its id and stats sized to the schema), or nullopt.
Result<std::optional<std::pair<std::int64_t, EvaluationStats>>> LoadEvaluation(
    Connection* connection, const CaseBaseInfo& casebase, const EvaluationKey& key);
Result<std::int64_t> InsertEvaluation(Connection* connection, const EvaluationKey& key);
// Writes n, failures and the per-feature statistics (one BLOB, experience_values.h) of
// evaluation `id` in one UPDATE; with `stored` (what the row holds now) equal to `stats`,
// nothing. `casebase` is unused since schema version 3 (kept for the callers).
Status SaveEvaluation(Connection* connection, const CaseBaseInfo& casebase, std::int64_t id,
                      const EvaluationStats& stats, const EvaluationStats* stored = nullptr);
Status DeleteEvaluation(Connection* connection, std::int64_t id);
// Folds the evaluation's remaining contributions in id order.
Result<EvaluationStats> RecomputeEvaluation(Connection* connection, const CaseBaseInfo& casebase,
                                            std::int64_t id);
// The stats of evaluation `id` as stored (n, failures and the feature rows).
Result<EvaluationStats> LoadEvaluationStats(Connection* connection, const CaseBaseInfo& casebase,
                                            std::int64_t id);
// Per-feature rows of an aggregate (table aggregate_stats), sized to the schema.
Result<std::vector<FeatureStats>> LoadAggregateFeatures(Connection* connection,
                                                        const CaseBaseInfo& casebase,
                                                        std::int64_t aggregate_id);

}  // namespace bblib
