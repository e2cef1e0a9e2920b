#include "storage/value_migrations.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "storage/experience_values.h"

namespace bblib {

namespace {

// Rows converted per round (bounds the memory of a migration on large libraries).
constexpr std::int64_t kMigrationChunk = 2048;

}  // namespace

Status MoveExperienceValuesIntoBlobs(Connection* connection) {
  // Each feature's index in its case base's schema order: its rank by position, exactly as
  // LoadCaseBase numbers them.
  struct Feature {
    std::int64_t casebase;
    bool state;
    std::size_t index;
  };
  std::unordered_map<std::int64_t, Feature> features;
  std::map<std::int64_t, std::pair<std::size_t, std::size_t>> widths;  // (state, performance)
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, casebase_id, role FROM features WHERE role IN "
                            "('state', 'performance') ORDER BY casebase_id, role, position"));
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      bool state = stmt.Text(2) == "state";
      auto& width = widths[stmt.Int(1)];
      std::size_t& next = state ? width.first : width.second;
      features[stmt.Int(0)] = {stmt.Int(1), state, next++};
    }
  }
  struct Row {
    std::int64_t id;
    std::int64_t casebase;
    std::vector<double> state;
    std::vector<PerformanceValue> performance;
  };
  std::vector<Row> rows;
  std::string state_blob, performance_blob;
  std::int64_t after = 0;
  while (true) {
    rows.clear();
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt, connection->Prepare("SELECT id, casebase_id FROM experiences WHERE "
                                              "id > ? ORDER BY id LIMIT ?"));
      stmt.Bind(1, after).Bind(2, kMigrationChunk);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
        if (!row) break;
        auto width = widths[stmt.Int(1)];
        rows.push_back({stmt.Int(0), stmt.Int(1), std::vector<double>(width.first, kAbsent),
                        std::vector<PerformanceValue>(width.second)});
      }
    }
    if (rows.empty()) break;
    auto find = [&](std::int64_t id) -> Row* {
      auto it = std::lower_bound(rows.begin(), rows.end(), id,
                                 [](const Row& r, std::int64_t v) { return r.id < v; });
      return it != rows.end() && it->id == id ? &*it : nullptr;
    };
    // The feature's position in the row, or null for a row no reader of version 1 saw (a
    // feature of another role or case base: those readers skipped it too).
    auto index = [&](const Row& row, std::int64_t feature_id, bool state) -> const Feature* {
      auto it = features.find(feature_id);
      if (it == features.end() || it->second.casebase != row.casebase ||
          it->second.state != state) {
        return nullptr;
      }
      return &it->second;
    };
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT experience_id, feature_id, value FROM experience_state "
                              "WHERE experience_id BETWEEN ? AND ?"));
      stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
        if (!more) break;
        Row* row = find(stmt.Int(0));
        if (row == nullptr) continue;
        const Feature* feature = index(*row, stmt.Int(1), true);
        if (feature != nullptr) row->state[feature->index] = stmt.Double(2);
      }
    }
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT experience_id, feature_id, mean, std FROM "
                              "experience_performance WHERE experience_id BETWEEN ? AND ?"));
      stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
        if (!more) break;
        Row* row = find(stmt.Int(0));
        if (row == nullptr) continue;
        const Feature* feature = index(*row, stmt.Int(1), false);
        if (feature == nullptr) continue;
        row->performance[feature->index] = {stmt.Double(2),
                                            stmt.IsNull(3) ? kAbsent : stmt.Double(3)};
      }
    }
    for (const Row& row : rows) {
      EncodeStateValues(row.state, &state_blob);
      EncodePerformanceValues(row.performance, &performance_blob);
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("UPDATE experiences SET state = ?, performance = ? WHERE id = ?"));
      stmt.BindBlobRef(1, state_blob).BindBlobRef(2, performance_blob).Bind(3, row.id);
      BBLIB_RETURN_IF_ERROR(stmt.Run());
    }
    after = rows.back().id;
  }
  return connection->Exec("DROP TABLE experience_state; DROP TABLE experience_performance;");
}

Status MoveEvaluationStatsIntoBlobs(Connection* connection) {
  // Each performance feature's index in its case base's schema order (as LoadCaseBase).
  std::unordered_map<std::int64_t, std::pair<std::int64_t, std::size_t>> features;
  std::map<std::int64_t, std::size_t> widths;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, casebase_id FROM features WHERE role = 'performance' "
                            "ORDER BY casebase_id, position"));
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      features[stmt.Int(0)] = {stmt.Int(1), widths[stmt.Int(1)]++};
    }
  }
  struct Row {
    std::int64_t id;
    std::int64_t casebase;
    std::vector<FeatureStats> features;
  };
  std::vector<Row> rows;
  std::string blob;
  std::int64_t after = 0;
  while (true) {
    rows.clear();
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT v.id, x.casebase_id FROM evaluations v JOIN contexts x ON "
                              "x.id = v.context_id WHERE v.id > ? ORDER BY v.id LIMIT ?"));
      stmt.Bind(1, after).Bind(2, kMigrationChunk);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
        if (!row) break;
        rows.push_back(
            {stmt.Int(0), stmt.Int(1), std::vector<FeatureStats>(widths[stmt.Int(1)])});
      }
    }
    if (rows.empty()) break;
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT evaluation_id, feature_id, count, mean, m2, cycle_count, "
                            "cycle_mean FROM evaluation_stats WHERE evaluation_id BETWEEN ? "
                            "AND ?"));
    stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
      if (!more) break;
      auto it = std::lower_bound(rows.begin(), rows.end(), stmt.Int(0),
                                 [](const Row& r, std::int64_t v) { return r.id < v; });
      if (it == rows.end() || it->id != stmt.Int(0)) continue;
      auto feature = features.find(stmt.Int(1));
      if (feature == features.end() || feature->second.first != it->casebase) continue;
      it->features[feature->second.second] = {stmt.Int(2), stmt.Double(3), stmt.Double(4),
                                              stmt.Int(5), stmt.Double(6)};
    }
    for (const Row& row : rows) {
      EncodeFeatureStats(row.features, &blob);
      BBLIB_ASSIGN_OR_RETURN(Statement update,
                             connection->Prepare("UPDATE evaluations SET stats = ? WHERE id = ?"));
      update.BindBlobRef(1, blob).Bind(2, row.id);
      BBLIB_RETURN_IF_ERROR(update.Run());
    }
    after = rows.back().id;
  }
  return connection->Exec("DROP TABLE evaluation_stats;");
}

}  // namespace bblib
