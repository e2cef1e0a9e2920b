#include "storage/postgres/pg_evaluations.h"

#include <algorithm>
#include <map>
#include <string>

#include "core/experience.h"

namespace bblib::pg {

std::int64_t FindOrCreateContext(Tx& tx, const CaseBaseInfo& casebase, const Context& context,
                                 bool* created) {
  std::string key = context.Key(casebase.schema);
  *created = false;
  pqxx::result found =
      tx.exec_params("SELECT id FROM contexts WHERE casebase_id = $1 AND key = $2", casebase.id,
                     key);
  if (!found.empty()) return Int(found[0][0]);
  std::int64_t id = Int(tx.exec_params1(
      "INSERT INTO contexts (casebase_id, key) VALUES ($1, $2) RETURNING id", casebase.id,
      key)[0]);
  std::vector<std::int64_t> features, bins;
  for (std::size_t i = 0; i < context.bins.size() && i < casebase.state_ids.size(); ++i) {
    if (context.bins[i] < 0) continue;
    features.push_back(casebase.state_ids[i]);
    bins.push_back(context.bins[i]);
  }
  if (!features.empty()) {
    tx.exec_params(
        "INSERT INTO context_bins (context_id, feature_id, bin) SELECT $1, f, b FROM "
        "unnest($2::bigint[], $3::int[]) AS u(f, b)",
        id, IntArray(features), IntArray(bins));
  }
  *created = true;
  return id;
}

Context LoadContext(Tx& tx, const CaseBaseInfo& casebase, std::int64_t context_id) {
  Context context;
  context.bins.assign(casebase.schema.state.size(), Context::kMissing);
  for (const auto& row : tx.exec_params(
           "SELECT feature_id, bin FROM context_bins WHERE context_id = $1", context_id)) {
    int index = casebase.StateIndex(Int(row[0]));
    if (index >= 0) context.bins[static_cast<std::size_t>(index)] = static_cast<int>(Int(row[1]));
  }
  return context;
}

namespace {

// Reads (feature_id, count, mean, m2, cycle_count, cycle_mean) rows, sized to the schema.
std::vector<FeatureStats> ReadFeatureRows(const pqxx::result& rows,
                                          const CaseBaseInfo& casebase) {
  std::vector<FeatureStats> features(casebase.schema.performance.size());
  for (const auto& row : rows) {
    int index = casebase.PerformanceIndex(Int(row[0]));
    if (index < 0) continue;
    features[static_cast<std::size_t>(index)] = {Int(row[1]), Double(row[2]), Double(row[3]),
                                                 Int(row[4]), Double(row[5])};
  }
  return features;
}

}  // namespace

std::vector<FeatureStats> LoadAggregateFeatures(Tx& tx, const CaseBaseInfo& casebase,
                                                std::int64_t aggregate_id) {
  return ReadFeatureRows(
      tx.exec_params("SELECT feature_id, count, mean, m2, cycle_count, cycle_mean FROM "
                     "aggregate_stats WHERE aggregate_id = $1",
                     aggregate_id),
      casebase);
}

std::optional<std::pair<std::int64_t, EvaluationStats>> LoadEvaluation(
    Tx& tx, const CaseBaseInfo& casebase, const EvaluationKey& key) {
  pqxx::result r = tx.exec_params(
      "SELECT id, n, failures FROM evaluations WHERE configuration_id = $1 AND context_id = $2 "
      "AND setup = $3",
      key.configuration_id, key.context_id, key.setup);
  if (r.empty()) return std::nullopt;
  std::int64_t id = Int(r[0][0]);
  EvaluationStats stats;
  stats.n = Int(r[0][1]);
  stats.failures = Int(r[0][2]);
  stats.features = ReadFeatureRows(
      tx.exec_params("SELECT feature_id, count, mean, m2, cycle_count, cycle_mean FROM "
                     "evaluation_stats WHERE evaluation_id = $1",
                     id),
      casebase);
  return std::make_pair(id, std::move(stats));
}

std::int64_t InsertEvaluation(Tx& tx, const EvaluationKey& key) {
  return Int(tx.exec_params1(
      "INSERT INTO evaluations (configuration_id, context_id, setup, n, failures) VALUES ($1, "
      "$2, $3, 0, 0) RETURNING id",
      key.configuration_id, key.context_id, key.setup)[0]);
}

void SaveEvaluation(Tx& tx, const CaseBaseInfo& casebase, std::int64_t id,
                    const EvaluationStats& stats) {
  SaveEvaluations(tx, casebase, {{id, &stats}});
}

void SaveEvaluations(Tx& tx, const CaseBaseInfo& casebase,
                     const std::vector<std::pair<std::int64_t, const EvaluationStats*>>& rows) {
  if (rows.empty()) return;
  std::vector<std::int64_t> ids, ns, failures;
  std::vector<std::int64_t> empty_evaluations, empty_features;
  std::vector<std::int64_t> evaluations, features, counts, cycle_counts;
  std::vector<double> means, m2s, cycle_means;
  for (const auto& [id, stats] : rows) {
    ids.push_back(id);
    ns.push_back(stats->n);
    failures.push_back(stats->failures);
    for (std::size_t i = 0; i < stats->features.size() && i < casebase.performance_ids.size();
         ++i) {
      const FeatureStats& f = stats->features[i];
      if (f.count == 0 && f.cycle_count == 0) {
        empty_evaluations.push_back(id);
        empty_features.push_back(casebase.performance_ids[i]);
        continue;
      }
      evaluations.push_back(id);
      features.push_back(casebase.performance_ids[i]);
      counts.push_back(f.count);
      means.push_back(f.mean);
      m2s.push_back(f.m2);
      cycle_counts.push_back(f.cycle_count);
      cycle_means.push_back(f.cycle_mean);
    }
  }
  tx.exec_params(
      "UPDATE evaluations v SET n = u.n, failures = u.f FROM unnest($1::bigint[], "
      "$2::bigint[], $3::bigint[]) AS u(id, n, f) WHERE v.id = u.id",
      IntArray(ids), IntArray(ns), IntArray(failures));
  if (!empty_evaluations.empty()) {
    tx.exec_params(
        "DELETE FROM evaluation_stats s USING unnest($1::bigint[], $2::bigint[]) AS u(e, f) "
        "WHERE s.evaluation_id = u.e AND s.feature_id = u.f",
        IntArray(empty_evaluations), IntArray(empty_features));
  }
  if (evaluations.empty()) return;
  // An upsert: the incremental update of the evaluations' feature rows.
  tx.exec_params(
      "INSERT INTO evaluation_stats (evaluation_id, feature_id, count, mean, m2, cycle_count, "
      "cycle_mean) SELECT e, f, c, m, s, cc, cm FROM unnest($1::bigint[], $2::bigint[], "
      "$3::bigint[], $4::float8[], $5::float8[], $6::bigint[], $7::float8[]) AS u(e, f, c, m, "
      "s, cc, cm) ON CONFLICT (evaluation_id, feature_id) DO UPDATE SET count = excluded.count, "
      "mean = excluded.mean, m2 = excluded.m2, cycle_count = excluded.cycle_count, "
      "cycle_mean = excluded.cycle_mean",
      IntArray(evaluations), IntArray(features), IntArray(counts), DoubleArray(means),
      DoubleArray(m2s), IntArray(cycle_counts), DoubleArray(cycle_means));
}

void DeleteEvaluation(Tx& tx, std::int64_t id) {
  tx.exec_params("DELETE FROM evaluations WHERE id = $1", id);
}

EvaluationStats RecomputeEvaluation(Tx& tx, const CaseBaseInfo& casebase, std::int64_t id) {
  std::size_t width = casebase.schema.performance.size();
  // Contributions: (contribution id, is_aggregate).
  std::vector<std::pair<std::int64_t, bool>> order;
  std::map<std::int64_t, std::pair<bool, std::vector<std::pair<double, double>>>> experiences;
  for (const auto& row :
       tx.exec_params("SELECT id, outcome FROM experiences WHERE evaluation_id = $1", id)) {
    order.emplace_back(Int(row[0]), false);
    experiences[Int(row[0])] = {Text(row[1]) == "failure",
                                std::vector<std::pair<double, double>>(width, {kAbsent, kAbsent})};
  }
  for (const auto& row : tx.exec_params(
           "SELECT p.experience_id, p.feature_id, p.mean, p.std FROM experiences e JOIN "
           "experience_performance p ON p.experience_id = e.id WHERE e.evaluation_id = $1",
           id)) {
    int index = casebase.PerformanceIndex(Int(row[1]));
    if (index < 0) continue;
    experiences[Int(row[0])].second[static_cast<std::size_t>(index)] = {
        Double(row[2]), row[3].is_null() ? kAbsent : Double(row[3])};
  }
  std::map<std::int64_t, EvaluationStats> aggregates;
  for (const auto& row :
       tx.exec_params("SELECT id, n, failures FROM aggregates WHERE evaluation_id = $1", id)) {
    order.emplace_back(Int(row[0]), true);
    aggregates[Int(row[0])] = EvaluationStats{Int(row[1]), Int(row[2]), {}};
  }
  for (auto& [aggregate_id, stats] : aggregates) {
    stats.features = LoadAggregateFeatures(tx, casebase, aggregate_id);
  }
  // Fold in contribution order, exactly as the incremental updates did.
  std::sort(order.begin(), order.end());
  EvaluationStats stats;
  stats.features.resize(width);
  for (const auto& [contribution, is_aggregate] : order) {
    if (is_aggregate) {
      stats = EvaluationStats::Merge(stats, aggregates[contribution]);
    } else {
      const auto& [failure, values] = experiences[contribution];
      AddExperienceValues(failure, values, &stats);
    }
  }
  return stats;
}

}  // namespace bblib::pg
