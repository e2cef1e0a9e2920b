#include "storage/postgres/pg_content.h"

#include <utility>

#include "storage/behavior_codec.h"

namespace bblib::pg {

namespace {

// The SQL of one name table (behavior_names or configuration_names).
struct NameSql {
  const char* what;      // "behavior", "configuration"
  const char* find;      // (casebase_id, name) -> owner id
  const char* names_of;  // (owner id) -> names by position
  const char* insert;    // (casebase_id, name, owner id): the next position
  const char* by_hash;   // (casebase_id, hash) -> owner id
};

constexpr NameSql kBehaviorNames = {
    "behavior",
    "SELECT behavior_id FROM behavior_names WHERE casebase_id = $1 AND name = $2",
    "SELECT name FROM behavior_names WHERE behavior_id = $1 ORDER BY position",
    "INSERT INTO behavior_names (casebase_id, name, behavior_id, position) VALUES ($1, $2, $3, "
    "(SELECT coalesce(max(position), -1) + 1 FROM behavior_names WHERE behavior_id = $3))",
    "SELECT id FROM behaviors WHERE casebase_id = $1 AND hash = $2"};

constexpr NameSql kConfigurationNames = {
    "configuration",
    "SELECT configuration_id FROM configuration_names WHERE casebase_id = $1 AND name = $2",
    "SELECT name FROM configuration_names WHERE configuration_id = $1 ORDER BY position",
    "INSERT INTO configuration_names (casebase_id, name, configuration_id, position) VALUES "
    "($1, $2, $3, (SELECT coalesce(max(position), -1) + 1 FROM configuration_names WHERE "
    "configuration_id = $3))",
    "SELECT id FROM configurations WHERE casebase_id = $1 AND hash = $2"};

std::optional<std::int64_t> LookUp(Tx& tx, const char* sql, std::int64_t casebase_id,
                                   const std::string& key) {
  pqxx::result r = tx.exec_params(sql, casebase_id, key);
  if (r.empty()) return std::nullopt;
  return Int(r[0][0]);
}

Result<std::vector<std::string>> NamesOf(Tx& tx, const NameSql& sql, std::int64_t id) {
  std::vector<std::string> names;
  for (const auto& row : tx.exec_params(sql.names_of, id)) names.push_back(Text(row[0]));
  if (names.empty()) return Internal(std::string(sql.what) + " without a name");
  return names;
}

void AddName(Tx& tx, const NameSql& sql, std::int64_t casebase_id, const std::string& name,
             std::int64_t id) {
  tx.exec_params(sql.insert, casebase_id, name, id);
}

// The naming rule shared by behaviors and configurations; `insert` stores new content and
// returns its row id.
template <typename Insert>
Result<PutReport> PutNamed(Tx& tx, const NameSql& sql, std::int64_t casebase_id,
                           const std::string& name, const std::vector<std::string>& aliases,
                           const std::string& hash, NamePolicy policy, Insert insert,
                           std::int64_t* id_out) {
  PutReport report;
  report.hash = hash;
  report.name = name;
  auto existing = LookUp(tx, sql.by_hash, casebase_id, hash);
  auto owner = LookUp(tx, sql.find, casebase_id, name);
  std::string clash = std::string(sql.what) + " '" + name + "' already exists with other content";
  std::int64_t id = 0;
  if (existing) {
    id = *existing;
    if (!owner) {
      AddName(tx, sql, casebase_id, name, id);
    } else if (*owner != id) {
      if (policy == NamePolicy::kConflict) return Conflict(clash);
      BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(tx, sql, id));
      report.name = names.front();
      report.renamed = true;
    }
  } else {
    if (owner) {
      if (policy == NamePolicy::kConflict) return Conflict(clash);
      report.name = RenamedName(name, hash);
      report.renamed = true;
      if (LookUp(tx, sql.find, casebase_id, report.name)) {
        return Conflict(clash + ", and so does its rename '" + report.name + "'");
      }
    }
    id = insert();
    AddName(tx, sql, casebase_id, report.name, id);
    report.created = true;
  }
  for (const std::string& alias : aliases) {
    if (!LookUp(tx, sql.find, casebase_id, alias)) AddName(tx, sql, casebase_id, alias, id);
  }
  *id_out = id;
  return report;
}

struct BehaviorRef {
  std::int64_t id = 0;
  std::string hash;
  std::string kind;
};

// Resolves a behavior name of a configuration: within the import first, then the library.
Result<BehaviorRef> ResolveBehavior(Tx& tx, std::int64_t casebase_id, const LocalNames* local,
                                    const std::string& name, const std::string& configuration,
                                    const std::string& field) {
  std::optional<std::int64_t> id;
  if (local != nullptr) {
    auto found = local->find(name);
    if (found != local->end()) id = found->second;
  }
  if (!id) id = FindBehaviorId(tx, casebase_id, name);
  if (!id) {
    return Unprocessable("configuration '" + configuration + "' names unknown behavior '" +
                             name + "'",
                         field);
  }
  pqxx::result r = tx.exec_params("SELECT hash, kind FROM behaviors WHERE id = $1", *id);
  if (r.empty()) return Internal("behavior name without content");
  return BehaviorRef{*id, Text(r[0][0]), Text(r[0][1])};
}

// Ids of the primary names of a case base's behaviors or configurations, by name (byte order).
std::vector<std::int64_t> PrimaryIds(Tx& tx, const char* sql, std::int64_t casebase_id) {
  std::vector<std::int64_t> ids;
  for (const auto& row : tx.exec_params(sql, casebase_id)) ids.push_back(Int(row[0]));
  return ids;
}

}  // namespace

std::optional<std::int64_t> FindBehaviorId(Tx& tx, std::int64_t casebase_id,
                                           const std::string& name) {
  return LookUp(tx, kBehaviorNames.find, casebase_id, name);
}

Result<PutReport> PutBehaviorRow(Tx& tx, const CaseBaseInfo& casebase, const Behavior& incoming,
                                 NamePolicy policy, std::int64_t* id) {
  Behavior behavior = incoming;
  if (behavior.kind == BehaviorKind::kGraph) behavior.graph.Canonicalize();
  BBLIB_RETURN_IF_ERROR(behavior.Validate());
  BBLIB_RETURN_IF_ERROR(behavior.CheckRanges(casebase.schema));
  for (std::size_t i = 0; i < behavior.aliases.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(ValidateName(behavior.aliases[i], "/aliases/" + std::to_string(i)));
  }
  std::string canonical = behavior.CanonicalJson();
  std::string hash = behavior.Hash();
  auto insert = [&]() -> std::int64_t {
    pqxx::row row = tx.exec_params1(
        "INSERT INTO behaviors (casebase_id, hash, kind, canonical) VALUES ($1, $2, $3, $4) "
        "RETURNING id",
        casebase.id, hash, std::string(BehaviorKindName(behavior.kind)), canonical);
    return Int(row[0]);
  };
  return PutNamed(tx, kBehaviorNames, casebase.id, behavior.name, behavior.aliases, hash, policy,
                  insert, id);
}

Result<Behavior> ReadBehaviorRow(Tx& tx, std::int64_t id) {
  pqxx::result r = tx.exec_params("SELECT canonical, hash FROM behaviors WHERE id = $1", id);
  if (r.empty()) return NotFound("behavior row " + std::to_string(id) + " does not exist");
  BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(tx, kBehaviorNames, id));
  BBLIB_ASSIGN_OR_RETURN(Behavior behavior,
                         DecodeCanonicalBehavior(Text(r[0][0]), Text(r[0][1]),
                                                 "behavior '" + names[0] + "'"));
  behavior.name = names[0];
  behavior.aliases.assign(names.begin() + 1, names.end());
  return behavior;
}

Result<std::vector<Behavior>> ReadBehaviors(Tx& tx, std::int64_t casebase_id) {
  std::vector<Behavior> out;
  for (std::int64_t id : PrimaryIds(tx,
                                    "SELECT behavior_id FROM behavior_names WHERE casebase_id = "
                                    "$1 AND position = 0 ORDER BY name COLLATE \"C\"",
                                    casebase_id)) {
    BBLIB_ASSIGN_OR_RETURN(Behavior behavior, ReadBehaviorRow(tx, id));
    out.push_back(std::move(behavior));
  }
  return out;
}

std::optional<ConfigRef> FindConfiguration(Tx& tx, std::int64_t casebase_id,
                                           const std::string& name) {
  pqxx::result r = tx.exec_params(
      "SELECT c.id, p.name, c.hash FROM configuration_names n JOIN configurations c ON c.id = "
      "n.configuration_id JOIN configuration_names p ON p.configuration_id = c.id AND "
      "p.position = 0 WHERE n.casebase_id = $1 AND n.name = $2",
      casebase_id, name);
  if (r.empty()) return std::nullopt;
  return ConfigRef{Int(r[0][0]), Text(r[0][1]), Text(r[0][2])};
}

Result<ConfigRef> ConfigurationRef(Tx& tx, std::int64_t id) {
  pqxx::result r = tx.exec_params(
      "SELECT c.hash, n.name FROM configurations c JOIN configuration_names n ON "
      "n.configuration_id = c.id AND n.position = 0 WHERE c.id = $1",
      id);
  if (r.empty()) return NotFound("configuration row " + std::to_string(id) + " does not exist");
  return ConfigRef{id, Text(r[0][1]), Text(r[0][0])};
}

Result<PutReport> PutConfigurationRow(Tx& tx, const CaseBaseInfo& casebase,
                                      const ConfigurationSpec& spec, NamePolicy policy,
                                      const LocalNames* local, std::int64_t* id) {
  BBLIB_RETURN_IF_ERROR(spec.Validate());
  for (std::size_t i = 0; i < spec.aliases.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(ValidateName(spec.aliases[i], "/aliases/" + std::to_string(i)));
  }
  Configuration configuration;
  configuration.name = spec.name;
  configuration.merge_type = spec.merge_type;
  std::optional<std::int64_t> topology_id;
  if (!spec.topology.empty()) {
    BBLIB_ASSIGN_OR_RETURN(BehaviorRef topology,
                           ResolveBehavior(tx, casebase.id, local, spec.topology, spec.name,
                                           "/topology"));
    if (topology.kind != "graph") {
      return Unprocessable("topology '" + spec.topology + "' is not a graph behavior",
                           "/topology");
    }
    configuration.topology_hash = topology.hash;
    topology_id = topology.id;
  }
  std::vector<std::int64_t> member_ids;
  std::vector<double> weights;
  for (const auto& [name, weight] : spec.behaviors) {
    std::string field = "/behaviors/" + name;
    BBLIB_ASSIGN_OR_RETURN(BehaviorRef behavior,
                           ResolveBehavior(tx, casebase.id, local, name, spec.name, field));
    if (behavior.kind != "parameter") {
      return Unprocessable("behavior '" + name + "' of a configuration must be a parameter "
                           "behavior", field);
    }
    if (!configuration.behaviors.emplace(behavior.hash, weight).second) {
      return Unprocessable("behavior '" + name + "' is listed twice (under another name)",
                           field);
    }
    member_ids.push_back(behavior.id);
    weights.push_back(weight);
  }
  std::string canonical = configuration.CanonicalJson();
  std::string hash = configuration.Hash();
  auto insert = [&]() -> std::int64_t {
    pqxx::row row =
        topology_id
            ? tx.exec_params1("INSERT INTO configurations (casebase_id, hash, topology_id, "
                              "merge_type, canonical) VALUES ($1, $2, $3, $4, $5) RETURNING id",
                              casebase.id, hash, *topology_id, spec.merge_type, canonical)
            : tx.exec_params1("INSERT INTO configurations (casebase_id, hash, topology_id, "
                              "merge_type, canonical) VALUES ($1, $2, NULL, $3, $4) RETURNING id",
                              casebase.id, hash, spec.merge_type, canonical);
    std::int64_t configuration_id = Int(row[0]);
    if (!member_ids.empty()) {
      tx.exec_params(
          "INSERT INTO configuration_behaviors (configuration_id, position, behavior_id, "
          "weight) SELECT $1, u.o - 1, u.b, u.w FROM unnest($2::bigint[], $3::float8[]) WITH "
          "ORDINALITY AS u(b, w, o)",
          configuration_id, IntArray(member_ids), DoubleArray(weights));
    }
    return configuration_id;
  };
  return PutNamed(tx, kConfigurationNames, casebase.id, spec.name, spec.aliases, hash, policy,
                  insert, id);
}

Result<ConfigurationSpec> ReadConfigurationRow(Tx& tx, std::int64_t id) {
  ConfigurationSpec spec;
  pqxx::result r =
      tx.exec_params("SELECT merge_type, topology_id FROM configurations WHERE id = $1", id);
  if (r.empty()) return NotFound("configuration row " + std::to_string(id) + " does not exist");
  spec.merge_type = Text(r[0][0]);
  BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(tx, kConfigurationNames, id));
  spec.name = names[0];
  spec.aliases.assign(names.begin() + 1, names.end());
  if (!r[0][1].is_null()) {
    BBLIB_ASSIGN_OR_RETURN(auto topology, NamesOf(tx, kBehaviorNames, Int(r[0][1])));
    spec.topology = topology[0];
  }
  for (const auto& row : tx.exec_params(
           "SELECT n.name, m.weight FROM configuration_behaviors m JOIN behavior_names n ON "
           "n.behavior_id = m.behavior_id AND n.position = 0 WHERE m.configuration_id = $1 "
           "ORDER BY m.position",
           id)) {
    spec.behaviors.emplace_back(Text(row[0]), Double(row[1]));
  }
  return spec;
}

Result<std::vector<ConfigurationSpec>> ReadConfigurations(Tx& tx, std::int64_t casebase_id) {
  std::vector<ConfigurationSpec> out;
  for (std::int64_t id : PrimaryIds(tx,
                                    "SELECT configuration_id FROM configuration_names WHERE "
                                    "casebase_id = $1 AND position = 0 ORDER BY name COLLATE "
                                    "\"C\"",
                                    casebase_id)) {
    BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec spec, ReadConfigurationRow(tx, id));
    out.push_back(std::move(spec));
  }
  return out;
}

}  // namespace bblib::pg
