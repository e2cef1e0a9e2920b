// Reads a behavior back from the canonical JSON the store keeps (Behavior::CanonicalJson()):
// a small reader for exactly that form (objects, arrays, strings, numbers, booleans, null),
// so storage needs no JSON library. The stored hash is checked against the decoded content,
// so a damaged row is reported instead of being returned. Pure functions; thread-safe.
#pragma once

#include <string>

#include "core/behavior.h"
#include "core/status.h"

namespace bblib {

// Decodes `canonical` (without name and aliases); kDataLoss naming `what` when it is not the
// canonical form or does not hash to `hash`.
Result<Behavior> DecodeCanonicalBehavior(const std::string& canonical, const std::string& hash,
                                         const std::string& what);

}  // namespace bblib
