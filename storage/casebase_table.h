// Case bases and their features in the database (tables casebases, features, feature_aliases):
// loading a schema with the row ids of its features, creating a case base, appending a feature.
// Functions over a borrowed connection; the caller holds the transaction. Thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/schema.h"
#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

// A case base as the store works with it: its schema and the row ids of its features, in
// schema order (state_ids[i] is the row of schema.state[i]).
struct CaseBaseInfo {
  std::int64_t id = 0;
  std::int64_t revision = 0;
  Schema schema;
  std::vector<std::int64_t> state_ids;
  std::vector<std::int64_t> performance_ids;
  std::vector<std::int64_t> parameter_ids;

  // Index of a performance / state feature row id in schema order, or -1.
  int PerformanceIndex(std::int64_t feature_id) const;
  int StateIndex(std::int64_t feature_id) const;
};

// The case base named `name`, or nullopt.
Result<std::optional<CaseBaseInfo>> LoadCaseBase(Connection* connection, const std::string& name);
// The revision of `name` (-1 when it does not exist): a cheap staleness check for caches.
Result<std::int64_t> CaseBaseRevision(Connection* connection, const std::string& name);
// Case base names in byte order.
Result<std::vector<std::string>> ListCaseBaseNames(Connection* connection);
// Inserts a validated schema whose name is free.
Status InsertCaseBase(Connection* connection, const Schema& schema);
// Appends one feature (role "state", "performance" or "parameter") at `position` and bumps the
// revision. Pass exactly one of the feature pointers.
Status AppendFeature(Connection* connection, std::int64_t casebase_id, int position,
                     const StateFeature* state, const PerformanceFeature* performance,
                     const ParameterRange* parameter);

}  // namespace bblib
