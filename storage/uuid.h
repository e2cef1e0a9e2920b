// Random (version 4) UUIDs from /dev/urandom, RFC 4122 section 4.4. Thread-safe.
#pragma once

#include <string>

#include "core/status.h"

namespace bblib {

// "xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx" in lower-case hex; kInternal when /dev/urandom fails.
Result<std::string> NewUuidV4();

}  // namespace bblib
