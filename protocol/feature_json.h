// POST /v1/casebases/{cb}/features: schema growth over HTTP (SPEC section 3). The body holds
// exactly one of {"state_feature": {...}} or {"performance_feature": {...}}, each in the shape of
// the schema body's entries. Thread-safe.
#pragma once

#include <string_view>

#include "core/schema.h"
#include "core/status.h"

namespace bblib {

struct FeatureAddition {
  bool state = true;  // false: a performance feature
  StateFeature state_feature;
  PerformanceFeature performance_feature;
};

Result<FeatureAddition> DecodeFeatureAdditionJson(std::string_view text);

}  // namespace bblib
