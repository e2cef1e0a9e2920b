#include "storage/postgres/pg_casebase.h"

#include <map>
#include <utility>

namespace bblib::pg {

namespace {

Optimum ParseOptimum(const std::string& text) {
  if (text == "min") return Optimum::kMin;
  if (text == "max") return Optimum::kMax;
  return Optimum::kNone;
}

}  // namespace

std::optional<std::pair<std::int64_t, std::int64_t>> CaseBaseRevision(Tx& tx,
                                                                      const std::string& name) {
  pqxx::result r = tx.exec_params("SELECT id, revision FROM casebases WHERE name = $1", name);
  if (r.empty()) return std::nullopt;
  return std::make_pair(Int(r[0][0]), Int(r[0][1]));
}

std::optional<CaseBaseInfo> LoadCaseBase(Tx& tx, const std::string& name) {
  auto found = CaseBaseRevision(tx, name);
  if (!found) return std::nullopt;
  CaseBaseInfo info;
  info.id = found->first;
  info.revision = found->second;
  info.schema.name = name;
  std::map<std::int64_t, std::vector<std::string>> aliases;
  for (const auto& row : tx.exec_params(
           "SELECT a.feature_id, a.alias FROM feature_aliases a JOIN features f ON f.id = "
           "a.feature_id WHERE f.casebase_id = $1 ORDER BY a.feature_id, a.position",
           info.id)) {
    aliases[Int(row[0])].push_back(Text(row[1]));
  }
  for (const auto& row : tx.exec_params(
           "SELECT id, role, name, unit, min, max, step, weight, kind, optimum FROM features "
           "WHERE casebase_id = $1 ORDER BY role, position",
           info.id)) {
    std::int64_t id = Int(row[0]);
    std::string role = Text(row[1]);
    std::vector<std::string> names = std::move(aliases[id]);
    if (role == "state") {
      info.schema.state.push_back({Text(row[2]), Text(row[3]), Double(row[4]), Double(row[5]),
                                   Double(row[6]), Double(row[7]), std::move(names)});
      info.state_ids.push_back(id);
    } else if (role == "performance") {
      info.schema.performance.push_back(
          {Text(row[2]), Text(row[3]), Double(row[4]), Double(row[5]),
           Text(row[8]) == "meta" ? PerformanceKind::kMeta : PerformanceKind::kAction,
           ParseOptimum(Text(row[9])), std::move(names)});
      info.performance_ids.push_back(id);
    } else {
      info.schema.parameters.push_back({Text(row[2]), Text(row[3]), Double(row[4]),
                                        Double(row[5])});
      info.parameter_ids.push_back(id);
    }
  }
  return info;
}

std::vector<std::string> ListCaseBaseNames(Tx& tx) {
  std::vector<std::string> names;
  // COLLATE "C": byte order, as SQLite sorts.
  for (const auto& row : tx.exec("SELECT name FROM casebases ORDER BY name COLLATE \"C\"")) {
    names.push_back(Text(row[0]));
  }
  return names;
}

void AppendFeature(Tx& tx, std::int64_t casebase_id, int position, const StateFeature* state,
                   const PerformanceFeature* performance, const ParameterRange* parameter) {
  const char* kInsert =
      "INSERT INTO features (casebase_id, role, position, name, unit, min, max, step, weight, "
      "kind, optimum) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11) RETURNING id";
  pqxx::result r;
  const std::vector<std::string>* aliases = nullptr;
  if (state != nullptr) {
    r = tx.exec_params(kInsert, casebase_id, "state", position, state->name, state->unit,
                       Num(state->min), Num(state->max), Num(state->step), Num(state->weight),
                       nullptr, nullptr);
    aliases = &state->aliases;
  } else if (performance != nullptr) {
    r = tx.exec_params(kInsert, casebase_id, "performance", position, performance->name,
                       performance->unit, Num(performance->min), Num(performance->max), nullptr,
                       nullptr, std::string(PerformanceKindName(performance->kind)),
                       std::string(OptimumName(performance->optimum)));
    aliases = &performance->aliases;
  } else {
    r = tx.exec_params(kInsert, casebase_id, "parameter", position, parameter->name,
                       parameter->unit, Num(parameter->min), Num(parameter->max), nullptr,
                       nullptr, nullptr, nullptr);
  }
  std::int64_t feature_id = Int(r[0][0]);
  if (aliases != nullptr && !aliases->empty()) {
    tx.exec_params(
        "INSERT INTO feature_aliases (feature_id, position, alias) SELECT $1, u.o - 1, u.a "
        "FROM unnest($2::text[]) WITH ORDINALITY AS u(a, o)",
        feature_id, TextArray(*aliases));
  }
  tx.exec_params("UPDATE casebases SET revision = revision + 1 WHERE id = $1", casebase_id);
}

void InsertCaseBase(Tx& tx, const Schema& schema) {
  pqxx::row row = tx.exec_params1("INSERT INTO casebases (name) VALUES ($1) RETURNING id",
                                  schema.name);
  std::int64_t id = Int(row[0]);
  for (std::size_t i = 0; i < schema.state.size(); ++i) {
    AppendFeature(tx, id, static_cast<int>(i), &schema.state[i], nullptr, nullptr);
  }
  for (std::size_t i = 0; i < schema.performance.size(); ++i) {
    AppendFeature(tx, id, static_cast<int>(i), nullptr, &schema.performance[i], nullptr);
  }
  for (std::size_t i = 0; i < schema.parameters.size(); ++i) {
    AppendFeature(tx, id, static_cast<int>(i), nullptr, nullptr, &schema.parameters[i]);
  }
}

}  // namespace bblib::pg
