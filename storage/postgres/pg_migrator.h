// Numbered schema migrations for PostgreSQL libraries (migrations/postgres/NNNN_what.sql,
// embedded at build time). Each applied migration is a row of the table schema_version
// (version, name, applied_at), which the runner creates itself; the library's version is the
// largest row. Migrate runs in the caller's transaction and takes a transaction-scoped advisory
// lock on the schema; PgStore also holds the same lock at session level from before that
// transaction begins (see pg_store.cc), so servers starting together migrate once. A library
// newer than the code is refused with kFailedPrecondition naming both versions. Throws pqxx exceptions (the caller,
// PgStore, converts them); thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "storage/migrator.h"
#include "storage/postgres/pg_values.h"

namespace bblib {

// The PostgreSQL migrations compiled into this binary, in version order.
const std::vector<Migration>& EmbeddedPgMigrations();

namespace pg {

int LatestSchemaVersion();

// The library's version in the transaction's current schema: 0 when it holds no library yet;
// kDataLoss when it has bblib-looking tables without schema_version; kFailedPrecondition when
// the search_path names no existing schema.
Result<int> ReadSchemaVersion(Tx& tx, const std::string& display);

// Applies the missing `migrations` up to `target` (-1: all) in the caller's transaction.
Status Migrate(Tx& tx, const std::vector<Migration>& migrations, const std::string& display,
               int target = -1);

}  // namespace pg
}  // namespace bblib
