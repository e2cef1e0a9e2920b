// Contexts and evaluations in a PostgreSQL library, and the recomputation of an evaluation from
// its contributions, as storage/evaluation_table.h does for SQLite: an evaluation is the fold of
// its contributions in contribution-id order (experiences by FeatureStats::Add / AddCycleStd,
// aggregates by EvaluationStats::Merge), which is also the order the incremental updates used,
// because writers are serialized and ids come from one sequence. Functions over the caller's
// transaction; they throw pqxx exceptions (PgStore converts them). Thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "core/context.h"
#include "core/stats.h"
#include "storage/casebase_table.h"
#include "storage/evaluation_table.h"
#include "storage/postgres/pg_values.h"

namespace bblib::pg {

// The context row of `context` (by Context::Key), created when new (`*created` set).
std::int64_t FindOrCreateContext(Tx& tx, const CaseBaseInfo& casebase, const Context& context,
                                 bool* created);
Context LoadContext(Tx& tx, const CaseBaseInfo& casebase, std::int64_t context_id);

// The evaluation of `key` (its id and stats sized to the schema), or nullopt.
std::optional<std::pair<std::int64_t, EvaluationStats>> LoadEvaluation(
    Tx& tx, const CaseBaseInfo& casebase, const EvaluationKey& key);
std::int64_t InsertEvaluation(Tx& tx, const EvaluationKey& key);
// Writes n, failures and the per-feature rows (count > 0; an upsert) of evaluation `id`.
void SaveEvaluation(Tx& tx, const CaseBaseInfo& casebase, std::int64_t id,
                    const EvaluationStats& stats);
// The same for several evaluations (distinct ids), in three statements.
void SaveEvaluations(Tx& tx, const CaseBaseInfo& casebase,
                     const std::vector<std::pair<std::int64_t, const EvaluationStats*>>& rows);
void DeleteEvaluation(Tx& tx, std::int64_t id);
// Folds the evaluation's remaining contributions in id order.
EvaluationStats RecomputeEvaluation(Tx& tx, const CaseBaseInfo& casebase, std::int64_t id);
// Per-feature rows of an aggregate, sized to the schema.
std::vector<FeatureStats> LoadAggregateFeatures(Tx& tx, const CaseBaseInfo& casebase,
                                                std::int64_t aggregate_id);

}  // namespace bblib::pg
