#include "storage/casebase_table.h"

#include <algorithm>

namespace bblib {

int CaseBaseInfo::PerformanceIndex(std::int64_t feature_id) const {
  auto it = std::find(performance_ids.begin(), performance_ids.end(), feature_id);
  return it == performance_ids.end() ? -1 : static_cast<int>(it - performance_ids.begin());
}

int CaseBaseInfo::StateIndex(std::int64_t feature_id) const {
  auto it = std::find(state_ids.begin(), state_ids.end(), feature_id);
  return it == state_ids.end() ? -1 : static_cast<int>(it - state_ids.begin());
}

namespace {

Optimum ParseOptimum(const std::string& text) {
  if (text == "min") return Optimum::kMin;
  if (text == "max") return Optimum::kMax;
  return Optimum::kNone;
}

Result<std::vector<std::string>> LoadAliases(Connection* connection, std::int64_t feature_id) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("SELECT alias FROM feature_aliases WHERE "
                                             "feature_id = ? ORDER BY position"));
  stmt.Bind(1, feature_id);
  std::vector<std::string> aliases;
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    aliases.push_back(stmt.Text(0));
  }
  return aliases;
}

Status InsertAliases(Connection* connection, std::int64_t feature_id,
                     const std::vector<std::string>& aliases) {
  for (std::size_t i = 0; i < aliases.size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                           connection->Prepare("INSERT INTO feature_aliases (feature_id, "
                                               "position, alias) VALUES (?, ?, ?)"));
    stmt.Bind(1, feature_id).Bind(2, static_cast<std::int64_t>(i)).Bind(3, aliases[i]);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  return Status::Ok();
}

}  // namespace

Result<std::int64_t> CaseBaseRevision(Connection* connection, const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("SELECT revision FROM casebases WHERE name = ?"));
  stmt.Bind(1, name);
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  return row ? stmt.Int(0) : std::int64_t{-1};
}

Result<std::optional<CaseBaseInfo>> LoadCaseBase(Connection* connection,
                                                  const std::string& name) {
  CaseBaseInfo info;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt, connection->Prepare("SELECT id, revision FROM casebases WHERE name = ?"));
    stmt.Bind(1, name);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) return std::optional<CaseBaseInfo>();
    info.id = stmt.Int(0);
    info.revision = stmt.Int(1);
  }
  info.schema.name = name;
  struct Row {
    std::int64_t id;
    std::string role, name, unit, kind, optimum;
    double min, max, step, weight;
  };
  std::vector<Row> rows;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, role, name, unit, min, max, step, weight, kind, optimum "
                            "FROM features WHERE casebase_id = ? ORDER BY role, position"));
    stmt.Bind(1, info.id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      rows.push_back({stmt.Int(0), stmt.Text(1), stmt.Text(2), stmt.Text(3), stmt.Text(8),
                      stmt.Text(9), stmt.Double(4), stmt.Double(5), stmt.Double(6),
                      stmt.Double(7)});
    }
  }
  for (const Row& row : rows) {
    BBLIB_ASSIGN_OR_RETURN(std::vector<std::string> aliases, LoadAliases(connection, row.id));
    if (row.role == "state") {
      info.schema.state.push_back({row.name, row.unit, row.min, row.max, row.step, row.weight,
                                   std::move(aliases)});
      info.state_ids.push_back(row.id);
    } else if (row.role == "performance") {
      info.schema.performance.push_back(
          {row.name, row.unit, row.min, row.max,
           row.kind == "meta" ? PerformanceKind::kMeta : PerformanceKind::kAction,
           ParseOptimum(row.optimum), std::move(aliases)});
      info.performance_ids.push_back(row.id);
    } else {
      info.schema.parameters.push_back({row.name, row.unit, row.min, row.max});
      info.parameter_ids.push_back(row.id);
    }
  }
  return std::optional<CaseBaseInfo>(std::move(info));
}

Result<std::vector<std::string>> ListCaseBaseNames(Connection* connection) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("SELECT name FROM casebases ORDER BY name"));
  std::vector<std::string> names;
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    names.push_back(stmt.Text(0));
  }
  return names;
}

Status AppendFeature(Connection* connection, std::int64_t casebase_id, int position,
                     const StateFeature* state, const PerformanceFeature* performance,
                     const ParameterRange* parameter) {
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("INSERT INTO features (casebase_id, role, position, name, unit, min, "
                          "max, step, weight, kind, optimum) "
                          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  stmt.Bind(1, casebase_id).Bind(3, position);
  const std::vector<std::string>* aliases = nullptr;
  if (state != nullptr) {
    stmt.Bind(2, std::string_view("state")).Bind(4, state->name).Bind(5, state->unit);
    stmt.Bind(6, state->min).Bind(7, state->max).Bind(8, state->step).Bind(9, state->weight);
    stmt.BindNull(10).BindNull(11);
    aliases = &state->aliases;
  } else if (performance != nullptr) {
    stmt.Bind(2, std::string_view("performance")).Bind(4, performance->name);
    stmt.Bind(5, performance->unit).Bind(6, performance->min).Bind(7, performance->max);
    stmt.BindNull(8).BindNull(9);
    stmt.Bind(10, std::string_view(PerformanceKindName(performance->kind)));
    stmt.Bind(11, std::string_view(OptimumName(performance->optimum)));
    aliases = &performance->aliases;
  } else {
    stmt.Bind(2, std::string_view("parameter")).Bind(4, parameter->name);
    stmt.Bind(5, parameter->unit).Bind(6, parameter->min).Bind(7, parameter->max);
    stmt.BindNull(8).BindNull(9).BindNull(10).BindNull(11);
  }
  BBLIB_RETURN_IF_ERROR(stmt.Run());
  std::int64_t feature_id = connection->LastInsertId();
  if (aliases != nullptr) BBLIB_RETURN_IF_ERROR(InsertAliases(connection, feature_id, *aliases));
  BBLIB_ASSIGN_OR_RETURN(
      Statement bump,
      connection->Prepare("UPDATE casebases SET revision = revision + 1 WHERE id = ?"));
  bump.Bind(1, casebase_id);
  return bump.Run();
}

Status InsertCaseBase(Connection* connection, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("INSERT INTO casebases (name) VALUES (?)"));
  stmt.Bind(1, schema.name);
  BBLIB_RETURN_IF_ERROR(stmt.Run());
  std::int64_t id = connection->LastInsertId();
  for (std::size_t i = 0; i < schema.state.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(AppendFeature(connection, id, static_cast<int>(i), &schema.state[i],
                                        nullptr, nullptr));
  }
  for (std::size_t i = 0; i < schema.performance.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(AppendFeature(connection, id, static_cast<int>(i), nullptr,
                                        &schema.performance[i], nullptr));
  }
  for (std::size_t i = 0; i < schema.parameters.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(AppendFeature(connection, id, static_cast<int>(i), nullptr, nullptr,
                                        &schema.parameters[i]));
  }
  return Status::Ok();
}

}  // namespace bblib
