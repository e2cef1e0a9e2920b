#include "storage/content_table.h"

#include <utility>

#include "storage/behavior_codec.h"

namespace bblib {

namespace {

// The SQL of one name table (behavior_names or configuration_names).
struct NameSql {
  const char* what;         // "behavior", "configuration"
  const char* find;         // (casebase_id, name) -> owner id
  const char* names_of;     // (owner id) -> names by position
  const char* insert;       // (casebase_id, name, owner id, position)
  const char* by_hash;      // (casebase_id, hash) -> owner id
};

constexpr NameSql kBehaviorNames = {
    "behavior",
    "SELECT behavior_id FROM behavior_names WHERE casebase_id = ? AND name = ?",
    "SELECT name FROM behavior_names WHERE behavior_id = ? ORDER BY position",
    "INSERT INTO behavior_names (casebase_id, name, behavior_id, position) VALUES (?, ?, ?, "
    "(SELECT coalesce(max(position), -1) + 1 FROM behavior_names WHERE behavior_id = ?3))",
    "SELECT id FROM behaviors WHERE casebase_id = ? AND hash = ?"};

constexpr NameSql kConfigurationNames = {
    "configuration",
    "SELECT configuration_id FROM configuration_names WHERE casebase_id = ? AND name = ?",
    "SELECT name FROM configuration_names WHERE configuration_id = ? ORDER BY position",
    "INSERT INTO configuration_names (casebase_id, name, configuration_id, position) VALUES "
    "(?, ?, ?, (SELECT coalesce(max(position), -1) + 1 FROM configuration_names WHERE "
    "configuration_id = ?3))",
    "SELECT id FROM configurations WHERE casebase_id = ? AND hash = ?"};

Result<std::optional<std::int64_t>> LookUp(Connection* connection, const char* sql,
                                           std::int64_t casebase_id, const std::string& key) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql));
  stmt.Bind(1, casebase_id).Bind(2, key);
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return std::optional<std::int64_t>();
  return std::optional<std::int64_t>(stmt.Int(0));
}

Result<std::vector<std::string>> NamesOf(Connection* connection, const NameSql& sql,
                                         std::int64_t id) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql.names_of));
  stmt.Bind(1, id);
  std::vector<std::string> names;
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    names.push_back(stmt.Text(0));
  }
  if (names.empty()) return Internal(std::string(sql.what) + " without a name");
  return names;
}

Status AddName(Connection* connection, const NameSql& sql, std::int64_t casebase_id,
               const std::string& name, std::int64_t id) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql.insert));
  stmt.Bind(1, casebase_id).Bind(2, name).Bind(3, id);
  return stmt.Run();
}

// The naming rule shared by behaviors and configurations; `insert` stores new content and
// returns its row id.
template <typename Insert>
Result<PutReport> PutNamed(Connection* connection, const NameSql& sql, std::int64_t casebase_id,
                           const std::string& name, const std::vector<std::string>& aliases,
                           const std::string& hash, NamePolicy policy, Insert insert,
                           std::int64_t* id_out) {
  PutReport report;
  report.hash = hash;
  report.name = name;
  BBLIB_ASSIGN_OR_RETURN(auto existing, LookUp(connection, sql.by_hash, casebase_id, hash));
  BBLIB_ASSIGN_OR_RETURN(auto owner, LookUp(connection, sql.find, casebase_id, name));
  std::string clash = std::string(sql.what) + " '" + name + "' already exists with other content";
  std::int64_t id = 0;
  if (existing) {
    id = *existing;
    if (!owner) {
      BBLIB_RETURN_IF_ERROR(AddName(connection, sql, casebase_id, name, id));
    } else if (*owner != id) {
      if (policy == NamePolicy::kConflict) return Conflict(clash);
      BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(connection, sql, id));
      report.name = names.front();
      report.renamed = true;
    }
  } else {
    if (owner) {
      if (policy == NamePolicy::kConflict) return Conflict(clash);
      report.name = RenamedName(name, hash);
      report.renamed = true;
      BBLIB_ASSIGN_OR_RETURN(auto taken, LookUp(connection, sql.find, casebase_id, report.name));
      if (taken) return Conflict(clash + ", and so does its rename '" + report.name + "'");
    }
    BBLIB_ASSIGN_OR_RETURN(id, insert());
    BBLIB_RETURN_IF_ERROR(AddName(connection, sql, casebase_id, report.name, id));
    report.created = true;
  }
  for (const std::string& alias : aliases) {
    BBLIB_ASSIGN_OR_RETURN(auto alias_owner, LookUp(connection, sql.find, casebase_id, alias));
    if (!alias_owner) BBLIB_RETURN_IF_ERROR(AddName(connection, sql, casebase_id, alias, id));
  }
  *id_out = id;
  return report;
}

}  // namespace

Result<std::optional<std::int64_t>> FindBehaviorId(Connection* connection,
                                                   std::int64_t casebase_id,
                                                   const std::string& name) {
  return LookUp(connection, kBehaviorNames.find, casebase_id, name);
}

Result<PutReport> PutBehaviorRow(Connection* connection, const CaseBaseInfo& casebase,
                                 const Behavior& incoming, NamePolicy policy, std::int64_t* id) {
  Behavior behavior = incoming;
  if (behavior.kind == BehaviorKind::kGraph) behavior.graph.Canonicalize();
  BBLIB_RETURN_IF_ERROR(behavior.Validate());
  BBLIB_RETURN_IF_ERROR(behavior.CheckRanges(casebase.schema));
  for (std::size_t i = 0; i < behavior.aliases.size(); ++i) {
    BBLIB_RETURN_IF_ERROR(ValidateName(behavior.aliases[i], "/aliases/" + std::to_string(i)));
  }
  std::string canonical = behavior.CanonicalJson();
  std::string hash = behavior.Hash();
  auto insert = [&]() -> Result<std::int64_t> {
    BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                           connection->Prepare("INSERT INTO behaviors (casebase_id, hash, kind, "
                                               "canonical) VALUES (?, ?, ?, ?)"));
    stmt.Bind(1, casebase.id).Bind(2, hash);
    stmt.Bind(3, std::string_view(BehaviorKindName(behavior.kind))).Bind(4, canonical);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
    return connection->LastInsertId();
  };
  return PutNamed(connection, kBehaviorNames, casebase.id, behavior.name, behavior.aliases, hash,
                  policy, insert, id);
}

Result<Behavior> ReadBehaviorRow(Connection* connection, std::int64_t id) {
  std::string canonical, hash;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt, connection->Prepare("SELECT canonical, hash FROM behaviors WHERE id = ?"));
    stmt.Bind(1, id);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) return NotFound("behavior row " + std::to_string(id) + " does not exist");
    canonical = stmt.Text(0);
    hash = stmt.Text(1);
  }
  BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(connection, kBehaviorNames, id));
  BBLIB_ASSIGN_OR_RETURN(Behavior behavior,
                         DecodeCanonicalBehavior(canonical, hash, "behavior '" + names[0] + "'"));
  behavior.name = names[0];
  behavior.aliases.assign(names.begin() + 1, names.end());
  return behavior;
}

// The ids of the first column of `sql`, which takes one integer parameter.
static Result<std::vector<std::int64_t>> ReadIds(Connection* connection, const char* sql,
                                                 std::int64_t key) {
  std::vector<std::int64_t> ids;
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql));
  stmt.Bind(1, key);
  while (true) {
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    ids.push_back(stmt.Int(0));
  }
  return ids;
}

Result<std::vector<Behavior>> ReadBehaviors(Connection* connection, std::int64_t casebase_id) {
  BBLIB_ASSIGN_OR_RETURN(
      std::vector<std::int64_t> ids,
      ReadIds(connection,
              "SELECT behavior_id FROM behavior_names WHERE casebase_id = ? AND position = 0 "
              "ORDER BY name",
              casebase_id));
  std::vector<Behavior> out;
  for (std::int64_t id : ids) {
    BBLIB_ASSIGN_OR_RETURN(Behavior behavior, ReadBehaviorRow(connection, id));
    out.push_back(std::move(behavior));
  }
  return out;
}

Result<std::optional<ConfigRef>> FindConfiguration(Connection* connection,
                                                   std::int64_t casebase_id,
                                                   const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(auto id, LookUp(connection, kConfigurationNames.find, casebase_id, name));
  if (!id) return std::optional<ConfigRef>();
  BBLIB_ASSIGN_OR_RETURN(ConfigRef ref, ConfigurationRef(connection, *id));
  return std::optional<ConfigRef>(std::move(ref));
}

Result<ConfigRef> ConfigurationRef(Connection* connection, std::int64_t id) {
  BBLIB_ASSIGN_OR_RETURN(
      Statement stmt,
      connection->Prepare("SELECT c.hash, n.name FROM configurations c JOIN configuration_names "
                          "n ON n.configuration_id = c.id AND n.position = 0 WHERE c.id = ?"));
  stmt.Bind(1, id);
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return NotFound("configuration row " + std::to_string(id) + " does not exist");
  return ConfigRef{id, stmt.Text(1), stmt.Text(0)};
}

namespace {

struct BehaviorRef {
  std::int64_t id = 0;
  std::string hash;
  std::string kind;
};

// Resolves a behavior name of a configuration: within the import first, then the library.
Result<BehaviorRef> ResolveBehavior(Connection* connection, std::int64_t casebase_id,
                                    const LocalNames* local, const std::string& name,
                                    const std::string& configuration, const std::string& field) {
  std::optional<std::int64_t> id;
  if (local != nullptr) {
    auto found = local->find(name);
    if (found != local->end()) id = found->second;
  }
  if (!id) {
    BBLIB_ASSIGN_OR_RETURN(id, FindBehaviorId(connection, casebase_id, name));
  }
  if (!id) {
    return Unprocessable("configuration '" + configuration + "' names unknown behavior '" +
                             name + "'",
                         field);
  }
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection->Prepare("SELECT hash, kind FROM behaviors WHERE id = ?"));
  stmt.Bind(1, *id);
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return Internal("behavior name without content");
  return BehaviorRef{*id, stmt.Text(0), stmt.Text(1)};
}

}  // namespace

Result<PutReport> PutConfigurationRow(Connection* connection, const CaseBaseInfo& casebase,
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
                           ResolveBehavior(connection, casebase.id, local, spec.topology,
                                           spec.name, "/topology"));
    if (topology.kind != "graph") {
      return Unprocessable("topology '" + spec.topology + "' is not a graph behavior",
                           "/topology");
    }
    configuration.topology_hash = topology.hash;
    topology_id = topology.id;
  }
  std::vector<std::pair<std::int64_t, double>> members;
  for (const auto& [name, weight] : spec.behaviors) {
    std::string field = "/behaviors/" + name;
    BBLIB_ASSIGN_OR_RETURN(BehaviorRef behavior, ResolveBehavior(connection, casebase.id, local,
                                                                 name, spec.name, field));
    if (behavior.kind != "parameter") {
      return Unprocessable("behavior '" + name + "' of a configuration must be a parameter "
                           "behavior", field);
    }
    if (!configuration.behaviors.emplace(behavior.hash, weight).second) {
      return Unprocessable("behavior '" + name + "' is listed twice (under another name)",
                           field);
    }
    members.emplace_back(behavior.id, weight);
  }
  std::string canonical = configuration.CanonicalJson();
  std::string hash = configuration.Hash();
  auto insert = [&]() -> Result<std::int64_t> {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("INSERT INTO configurations (casebase_id, hash, topology_id, "
                            "merge_type, canonical) VALUES (?, ?, ?, ?, ?)"));
    stmt.Bind(1, casebase.id).Bind(2, hash).Bind(4, spec.merge_type).Bind(5, canonical);
    if (topology_id) {
      stmt.Bind(3, *topology_id);
    } else {
      stmt.BindNull(3);
    }
    BBLIB_RETURN_IF_ERROR(stmt.Run());
    std::int64_t row = connection->LastInsertId();
    for (std::size_t i = 0; i < members.size(); ++i) {
      BBLIB_ASSIGN_OR_RETURN(
          Statement member,
          connection->Prepare("INSERT INTO configuration_behaviors (configuration_id, position, "
                              "behavior_id, weight) VALUES (?, ?, ?, ?)"));
      member.Bind(1, row).Bind(2, static_cast<std::int64_t>(i)).Bind(3, members[i].first);
      member.Bind(4, members[i].second);
      BBLIB_RETURN_IF_ERROR(member.Run());
    }
    return row;
  };
  return PutNamed(connection, kConfigurationNames, casebase.id, spec.name, spec.aliases, hash,
                  policy, insert, id);
}

Result<ConfigurationSpec> ReadConfigurationRow(Connection* connection, std::int64_t id) {
  ConfigurationSpec spec;
  std::optional<std::int64_t> topology_id;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT merge_type, topology_id FROM configurations WHERE id = ?"));
    stmt.Bind(1, id);
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) return NotFound("configuration row " + std::to_string(id) + " does not exist");
    spec.merge_type = stmt.Text(0);
    if (!stmt.IsNull(1)) topology_id = stmt.Int(1);
  }
  BBLIB_ASSIGN_OR_RETURN(auto names, NamesOf(connection, kConfigurationNames, id));
  spec.name = names[0];
  spec.aliases.assign(names.begin() + 1, names.end());
  if (topology_id) {
    BBLIB_ASSIGN_OR_RETURN(auto topology, NamesOf(connection, kBehaviorNames, *topology_id));
    spec.topology = topology[0];
  }
  std::vector<std::pair<std::int64_t, double>> members;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT behavior_id, weight FROM configuration_behaviors WHERE "
                            "configuration_id = ? ORDER BY position"));
    stmt.Bind(1, id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      members.emplace_back(stmt.Int(0), stmt.Double(1));
    }
  }
  for (const auto& [behavior_id, weight] : members) {
    BBLIB_ASSIGN_OR_RETURN(auto behavior_names, NamesOf(connection, kBehaviorNames, behavior_id));
    spec.behaviors.emplace_back(behavior_names[0], weight);
  }
  return spec;
}

Result<std::vector<ConfigurationSpec>> ReadConfigurations(Connection* connection,
                                                          std::int64_t casebase_id) {
  BBLIB_ASSIGN_OR_RETURN(
      std::vector<std::int64_t> ids,
      ReadIds(connection,
              "SELECT configuration_id FROM configuration_names WHERE casebase_id = ? AND "
              "position = 0 ORDER BY name",
              casebase_id));
  std::vector<ConfigurationSpec> out;
  for (std::int64_t id : ids) {
    BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec spec, ReadConfigurationRow(connection, id));
    out.push_back(std::move(spec));
  }
  return out;
}

}  // namespace bblib
