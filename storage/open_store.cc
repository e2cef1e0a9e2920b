// OpenStore: picks the engine from the location (SQLite paths now; PostgreSQL URLs later).
#include <string>

#include "storage/sqlite_store.h"
#include "storage/store.h"

namespace bblib {

Result<std::unique_ptr<Store>> OpenStore(const std::string& location,
                                         const OpenOptions& options) {
  if (location.empty()) return InvalidArgument("a library location (file path) is required");
  if (location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0) {
    // The URL may carry a password: name only the scheme.
    return Status(StatusCode::kUnavailable,
                  "PostgreSQL libraries (postgresql://...) are not supported yet: use an SQLite "
                  "file path");
  }
  return SqliteStore::Open(location, options);
}

}  // namespace bblib
