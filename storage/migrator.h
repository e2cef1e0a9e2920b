// Numbered schema migrations (migrations/NNNN_what.sql, embedded at build time). The database's
// PRAGMA user_version is the number of the last migration applied; Migrate applies the missing
// ones in order, each in its own BEGIN IMMEDIATE transaction together with its user_version,
// and refuses a database newer than the code. Thread-compatible (uses the given connection).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

struct Migration {
  int version = 0;    // NNNN of the file name; versions are 1, 2, 3 ... without gaps
  const char* name;   // file name, for messages
  const char* sql;
};

// The code step of the migration named `name` (run after its SQL, in its transaction), or
// null: data conversions SQL cannot express (0002_experience_values.sql builds BLOBs).
using MigrationStep = Status (*)(Connection* connection);
MigrationStep CodeStepOf(const char* name);

// The migrations compiled into this binary, in version order.
const std::vector<Migration>& EmbeddedMigrations();
// The version a fully migrated database has (the last embedded migration).
int LatestSchemaVersion();

// Applies `migrations` (version order) up to `target` (-1: all), each with its code step. Fails with
// kFailedPrecondition naming both versions when the database is newer than the last one.
Status Migrate(Connection* connection, const std::vector<Migration>& migrations,
               int target = -1);

// kFailedPrecondition when `version` is newer than `latest` (shared by read-only opens).
Status CheckNotNewer(const std::string& display, std::int64_t version, int latest);

}  // namespace bblib
