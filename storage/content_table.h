// Behaviors and configurations in the database, by content (tables behaviors, behavior_names,
// configurations, configuration_behaviors, configuration_names). Content is matched by hash;
// names map to content (position 0 is the primary name, the others aliases); a known name with
// other content is refused (NamePolicy::kConflict) or the incoming content is stored under
// RenamedName(name, hash) (kRename). Functions over a borrowed connection; the caller holds the
// transaction. Thread-compatible.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "storage/casebase_table.h"
#include "storage/sqlite_connection.h"
#include "storage/store.h"

namespace bblib {

// A configuration row as experiences refer to it.
struct ConfigRef {
  std::int64_t id = 0;
  std::string name;  // primary name
  std::string hash;
};

// Names known inside an import (name -> row id); resolved before the library's names.
using LocalNames = std::map<std::string, std::int64_t>;

Result<std::optional<std::int64_t>> FindBehaviorId(Connection* connection,
                                                   std::int64_t casebase_id,
                                                   const std::string& name);
Result<PutReport> PutBehaviorRow(Connection* connection, const CaseBaseInfo& casebase,
                                 const Behavior& behavior, NamePolicy policy, std::int64_t* id);
Result<Behavior> ReadBehaviorRow(Connection* connection, std::int64_t id);
Result<std::vector<Behavior>> ReadBehaviors(Connection* connection, std::int64_t casebase_id);

Result<std::optional<ConfigRef>> FindConfiguration(Connection* connection,
                                                   std::int64_t casebase_id,
                                                   const std::string& name);
// Resolves the spec's behavior names in `local` first (may be null), then in the library.
Result<PutReport> PutConfigurationRow(Connection* connection, const CaseBaseInfo& casebase,
                                      const ConfigurationSpec& spec, NamePolicy policy,
                                      const LocalNames* local, std::int64_t* id);
Result<ConfigurationSpec> ReadConfigurationRow(Connection* connection, std::int64_t id);
Result<std::vector<ConfigurationSpec>> ReadConfigurations(Connection* connection,
                                                          std::int64_t casebase_id);
// The primary name and hash of configuration row `id`.
Result<ConfigRef> ConfigurationRef(Connection* connection, std::int64_t id);

}  // namespace bblib
