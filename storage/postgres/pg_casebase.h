// Case bases and their features in a PostgreSQL library (tables casebases, features,
// feature_aliases), as storage/casebase_table.h does for SQLite: loading a schema with the row
// ids of its features, creating a case base, appending a feature. Functions over the caller's
// transaction; they throw pqxx exceptions (PgStore converts them). Thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/schema.h"
#include "storage/casebase_table.h"
#include "storage/postgres/pg_values.h"

namespace bblib::pg {

// The case base named `name`, or nullopt.
std::optional<CaseBaseInfo> LoadCaseBase(Tx& tx, const std::string& name);
// The id and revision of `name`, or nullopt (a cheap staleness check for caches).
std::optional<std::pair<std::int64_t, std::int64_t>> CaseBaseRevision(Tx& tx,
                                                                      const std::string& name);
std::vector<std::string> ListCaseBaseNames(Tx& tx);
// Inserts a validated schema whose name is free.
void InsertCaseBase(Tx& tx, const Schema& schema);
// Appends one feature at `position` and bumps the revision (exactly one pointer non-null).
void AppendFeature(Tx& tx, std::int64_t casebase_id, int position, const StateFeature* state,
                   const PerformanceFeature* performance, const ParameterRange* parameter);

}  // namespace bblib::pg
