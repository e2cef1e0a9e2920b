#include "storage/evaluation_table.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/experience.h"
#include "storage/experience_values.h"

namespace bblib {

void AddExperienceValues(bool failure, const std::vector<std::pair<double, double>>& performance,
                         EvaluationStats* stats) {
  stats->n += 1;
  if (failure) stats->failures += 1;
  for (std::size_t i = 0; i < performance.size() && i < stats->features.size(); ++i) {
    if (std::isnan(performance[i].first)) continue;
    stats->features[i].Add(performance[i].first);
    if (!std::isnan(performance[i].second)) stats->features[i].AddCycleStd(performance[i].second);
  }
}

void AddExperienceValues(bool failure, const std::vector<PerformanceValue>& performance,
                         EvaluationStats* stats) {
  stats->n += 1;
  if (failure) stats->failures += 1;
  for (std::size_t i = 0; i < performance.size() && i < stats->features.size(); ++i) {
    if (std::isnan(performance[i].mean)) continue;
    stats->features[i].Add(performance[i].mean);
    if (!std::isnan(performance[i].std)) stats->features[i].AddCycleStd(performance[i].std);
  }
}

Result<std::int64_t> FindOrCreateContext(Connection* connection, const CaseBaseInfo& casebase,
                                         const Context& context, bool* created) {
  std::string key = context.Key(casebase.schema);
  *created = false;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id FROM contexts WHERE casebase_id = ? AND key = ?"));
    stmt.Bind(1, casebase.id).Bind(2, key);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (row) return stmt.Int(0);
  }
  BBLIB_ASSIGN_OR_RETURN(
      Statement insert, connection->Prepare("INSERT INTO contexts (casebase_id, key) VALUES (?, ?)"));
  insert.Bind(1, casebase.id).Bind(2, key);
  BBLIB_RETURN_IF_ERROR(insert.Run());
  std::int64_t id = connection->LastInsertId();
  for (std::size_t i = 0; i < context.bins.size() && i < casebase.state_ids.size(); ++i) {
    if (context.bins[i] < 0) continue;
    BBLIB_ASSIGN_OR_RETURN(
        Statement bin, connection->Prepare("INSERT INTO context_bins (context_id, feature_id, "
                                           "bin) VALUES (?, ?, ?)"));
    bin.Bind(1, id).Bind(2, casebase.state_ids[i]).Bind(3, context.bins[i]);
    BBLIB_RETURN_IF_ERROR(bin.Run());
  }
  *created = true;
  return id;
}

Result<Context> LoadContext(Connection* connection, const CaseBaseInfo& casebase,
                            std::int64_t context_id) {
  Context context;
  context.bins.assign(casebase.schema.state.size(), Context::kMissing);
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("SELECT feature_id, bin FROM context_bins WHERE context_id = ?"));
  stmt.Bind(1, context_id);
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    int index = casebase.StateIndex(stmt.Int(0));
    if (index >= 0) context.bins[static_cast<std::size_t>(index)] = static_cast<int>(stmt.Int(1));
  }
  return context;
}

namespace {

// Reads (feature_id, count, mean, m2, cycle_count, cycle_mean) rows into `features`.
Status ReadFeatureRows(Statement& stmt, const CaseBaseInfo& casebase,
                       std::vector<FeatureStats>* features) {
  features->assign(casebase.schema.performance.size(), FeatureStats{});
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    int index = casebase.PerformanceIndex(stmt.Int(0));
    if (index < 0) continue;
    FeatureStats& f = (*features)[static_cast<std::size_t>(index)];
    f.count = stmt.Int(1);
    f.mean = stmt.Double(2);
    f.m2 = stmt.Double(3);
    f.cycle_count = stmt.Int(4);
    f.cycle_mean = stmt.Double(5);
  }
  return Status::Ok();
}

}  // namespace

Result<EvaluationStats> LoadEvaluationStats(Connection* connection, const CaseBaseInfo& casebase,
                                            std::int64_t id) {
  EvaluationStats stats;
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("SELECT n, failures, stats FROM evaluations WHERE id = ?"));
  stmt.Bind(1, id);
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return NotFound("evaluation row " + std::to_string(id) + " does not exist");
  stats.n = stmt.Int(0);
  stats.failures = stmt.Int(1);
  BBLIB_RETURN_IF_ERROR(
      DecodeFeatureStats(stmt.Blob(2), casebase.schema.performance.size(), &stats.features)
          .Prefixed(CorruptEvaluation(connection->display(), id)));
  return stats;
}

Result<std::vector<FeatureStats>> LoadAggregateFeatures(Connection* connection,
                                                        const CaseBaseInfo& casebase,
                                                        std::int64_t aggregate_id) {
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("SELECT feature_id, count, mean, m2, cycle_count, cycle_mean FROM "
                          "aggregate_stats WHERE aggregate_id = ?"));
  stmt.Bind(1, aggregate_id);
  std::vector<FeatureStats> features;
  BBLIB_RETURN_IF_ERROR(ReadFeatureRows(stmt, casebase, &features));
  return features;
}

Result<std::optional<std::pair<std::int64_t, EvaluationStats>>> LoadEvaluation(
    Connection* connection, const CaseBaseInfo& casebase, const EvaluationKey& key) {
  using Found = std::optional<std::pair<std::int64_t, EvaluationStats>>;
  std::int64_t id = 0;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id FROM evaluations WHERE configuration_id = ? AND "
                            "context_id = ? AND setup = ?"));
    stmt.Bind(1, key.configuration_id).Bind(2, key.context_id).Bind(3, key.setup);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) return Found();
    id = stmt.Int(0);
  }
  BBLIB_ASSIGN_OR_RETURN(EvaluationStats stats, LoadEvaluationStats(connection, casebase, id));
  return Found(std::make_pair(id, std::move(stats)));
}

Result<std::int64_t> InsertEvaluation(Connection* connection, const EvaluationKey& key) {
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("INSERT INTO evaluations (configuration_id, context_id, setup, n, "
                          "failures) VALUES (?, ?, ?, 0, 0)"));
  stmt.Bind(1, key.configuration_id).Bind(2, key.context_id).Bind(3, key.setup);
  BBLIB_RETURN_IF_ERROR(stmt.Run());
  return connection->LastInsertId();
}

Status SaveEvaluation(Connection* connection, const CaseBaseInfo& casebase, std::int64_t id,
                      const EvaluationStats& stats, const EvaluationStats* stored) {
  (void)casebase;  // the BLOB is positional: the features' row ids are not needed
  if (stored != nullptr && *stored == stats) return Status::Ok();
  // One statement: n, failures and every feature's statistics (experience_values.h). The
  // buffer is reused (one writer thread per connection; the text is bound, then released).
  thread_local std::string blob;
  EncodeFeatureStats(stats.features, &blob);
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("UPDATE evaluations SET n = ?, failures = ?, stats = ? WHERE id = ?"));
  stmt.Bind(1, stats.n).Bind(2, stats.failures).BindBlobRef(3, blob).Bind(4, id);
  return stmt.Run();
}

Status DeleteEvaluation(Connection* connection, std::int64_t id) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("DELETE FROM evaluations WHERE id = ?"));
  stmt.Bind(1, id);
  return stmt.Run();
}

Result<EvaluationStats> RecomputeEvaluation(Connection* connection, const CaseBaseInfo& casebase,
                                            std::int64_t id) {
  // Contributions: (contribution id, is_aggregate).
  std::vector<std::pair<std::int64_t, bool>> order;
  std::map<std::int64_t, std::pair<bool, std::vector<std::pair<double, double>>>> experiences;
  std::size_t width = casebase.schema.performance.size();
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, outcome, performance, origin, experience_id FROM "
                            "experiences WHERE evaluation_id = ?"));
    stmt.Bind(1, id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      order.emplace_back(stmt.Int(0), false);
      auto& experience = experiences[stmt.Int(0)];
      experience.first = stmt.Text(1) == "failure";
      Status values = DecodePerformanceValues(stmt.Blob(2), width, &experience.second);
      if (!values.ok()) {
        return values.Prefixed(
            CorruptExperience(connection->display(), stmt.Text(3), stmt.Text(4)));
      }
    }
  }
  std::map<std::int64_t, EvaluationStats> aggregates;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, n, failures FROM aggregates WHERE evaluation_id = ?"));
    stmt.Bind(1, id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      order.emplace_back(stmt.Int(0), true);
      aggregates[stmt.Int(0)] = EvaluationStats{stmt.Int(1), stmt.Int(2), {}};
    }
  }
  for (auto& [aggregate_id, stats] : aggregates) {
    BBLIB_ASSIGN_OR_RETURN(stats.features,
                           LoadAggregateFeatures(connection, casebase, aggregate_id));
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

}  // namespace bblib
