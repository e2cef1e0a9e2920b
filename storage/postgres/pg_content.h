// Behaviors and configurations in a PostgreSQL library, by content, with the naming rule of
// storage/content_table.h (content matched by hash; position 0 the primary name; a known name
// with other content refused under NamePolicy::kConflict or stored as RenamedName under
// kRename). Functions over the caller's transaction; validation failures are Status values,
// database failures pqxx exceptions (PgStore converts them). Thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/postgres/pg_values.h"
#include "storage/store.h"

namespace bblib::pg {

std::optional<std::int64_t> FindBehaviorId(Tx& tx, std::int64_t casebase_id,
                                           const std::string& name);
Result<PutReport> PutBehaviorRow(Tx& tx, const CaseBaseInfo& casebase, const Behavior& behavior,
                                 NamePolicy policy, std::int64_t* id);
Result<Behavior> ReadBehaviorRow(Tx& tx, std::int64_t id);
Result<std::vector<Behavior>> ReadBehaviors(Tx& tx, std::int64_t casebase_id);

std::optional<ConfigRef> FindConfiguration(Tx& tx, std::int64_t casebase_id,
                                           const std::string& name);
// Resolves the spec's behavior names in `local` first (may be null), then in the library.
Result<PutReport> PutConfigurationRow(Tx& tx, const CaseBaseInfo& casebase,
                                      const ConfigurationSpec& spec, NamePolicy policy,
                                      const LocalNames* local, std::int64_t* id);
Result<ConfigurationSpec> ReadConfigurationRow(Tx& tx, std::int64_t id);
Result<std::vector<ConfigurationSpec>> ReadConfigurations(Tx& tx, std::int64_t casebase_id);
// The primary name and hash of configuration row `id` (kNotFound when it does not exist).
Result<ConfigRef> ConfigurationRef(Tx& tx, std::int64_t id);

}  // namespace bblib::pg
