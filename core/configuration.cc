#include "core/configuration.h"

#include <cmath>
#include <set>

#include "core/behavior.h"
#include "core/canonical.h"
#include "core/sha256.h"

namespace bblib {

bool IsKnownConfigurationMerge(const std::string& merge_type) {
  return merge_type == "wta" || merge_type == "weighted";
}

Status ConfigurationSpec::Validate() const {
  BBLIB_RETURN_IF_ERROR(ValidateName(name, "/name"));
  if (behaviors.empty()) return Unprocessable("a configuration needs behaviors", "/behaviors");
  std::set<std::string> seen;
  for (const auto& [behavior, weight] : behaviors) {
    std::string field = "/behaviors/" + behavior;
    BBLIB_RETURN_IF_ERROR(ValidateName(behavior, field));
    if (!seen.insert(behavior).second) {
      return Unprocessable("behavior '" + behavior + "' is listed twice", field);
    }
    if (!std::isfinite(weight) || weight < 0) {
      return InvalidArgument("a behavior weight must be a finite number >= 0", field);
    }
  }
  if (!IsKnownConfigurationMerge(merge_type)) {
    return Unprocessable("unknown merge type '" + merge_type + "' (known: wta, weighted)",
                         "/merge_type");
  }
  return Status::Ok();
}

std::string Configuration::CanonicalJson() const {
  std::string out = "{\"behaviors\":[";
  bool first = true;
  for (const auto& [hash, weight] : behaviors) {
    if (!first) out += ",";
    first = false;
    out += "[" + JsonQuote(hash) + "," + FormatNumber(weight) + "]";
  }
  out += "],\"merge_type\":" + JsonQuote(merge_type) + ",\"topology\":";
  out += topology_hash.empty() ? "null" : JsonQuote(topology_hash);
  out += "}";
  return out;
}

std::string Configuration::Hash() const { return Sha256Hex(CanonicalJson()); }

}  // namespace bblib
