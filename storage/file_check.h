// Checks of a library file before and after SQLite opens it: the SQLite header (magic string,
// page count against the file size, so random bytes and truncated files are refused before
// anything touches them) and bblib's PRAGMA application_id (so a foreign SQLite file is refused
// by name). Pure functions over the file system and a connection; thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

// PRAGMA application_id of bblib libraries: "bblb" in ASCII.
inline constexpr std::int64_t kApplicationId = 0x62626C62;

// kDataLoss naming `path` when the file is not an SQLite database or is shorter than its
// header says. An empty file passes (SQLite treats it as a new database).
Status CheckSqliteHeader(const std::string& path);

// kDataLoss "<file> is not a bblib library" when the opened database carries another
// application_id, or none while holding tables. Sets `*is_new` when the database is empty.
Status CheckApplicationId(Connection* connection, bool* is_new);

}  // namespace bblib
