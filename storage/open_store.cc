// OpenStore: picks the engine from the location: postgresql:// and postgres:// URLs open a
// PgStore (when built with BBLIB_POSTGRES), anything else is an SQLite file path.
#include <string>

#include "storage/sqlite_store.h"
#include "storage/store.h"
#ifdef BBLIB_HAVE_POSTGRES
#include "storage/postgres/pg_store.h"
#include "storage/postgres/pg_values.h"
#endif

namespace bblib {

Result<std::unique_ptr<Store>> OpenStore(const std::string& location,
                                         const OpenOptions& options) {
  if (location.empty()) return InvalidArgument("a library location (file path) is required");
  if (location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0) {
#ifdef BBLIB_HAVE_POSTGRES
    return PgStore::Open(location, options);
#else
    // The URL may carry a password: name only the scheme.
    return Status(StatusCode::kUnavailable,
                  "this bblib was built without PostgreSQL support (BBLIB_POSTGRES=OFF): use an "
                  "SQLite file path, or rebuild with libpqxx-dev installed");
#endif
  }
  return SqliteStore::Open(location, options);
}

std::string RedactedLocation(const std::string& location) {
  const bool postgres =
      location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
  if (!postgres) return location;
#ifdef BBLIB_HAVE_POSTGRES
  return pg::RedactLocation(location);
#else
  return location.substr(0, location.find("://") + 3) + "...";
#endif
}

}  // namespace bblib
