// Opens a library file read-only for a test's checks, after its writer released it (no WAL is
// created, nothing is migrated; a missing file is an error, not a new library).
#pragma once

#include <memory>
#include <string>

#include "core/status.h"
#include "storage/store.h"

namespace bblib::testing {

Result<std::unique_ptr<Store>> OpenReadOnly(const std::string& path);

}  // namespace bblib::testing
