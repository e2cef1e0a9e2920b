// An evaluation as read from a library: one configuration x one context x one setup with its
// pooled statistics (SPEC section 2). Plain value, thread-compatible.
#pragma once

#include <string>

#include "core/context.h"
#include "core/stats.h"

namespace bblib {

struct EvaluationRecord {
  std::string configuration;       // primary name of the configuration
  std::string configuration_hash;  // its content address
  Context context;
  std::string setup;
  EvaluationStats stats;
};

}  // namespace bblib
