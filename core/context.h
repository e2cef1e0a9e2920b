// A context: a state-feature vector discretized by a schema (SPEC section 2). Bins are indexed
// by the schema's state features in order; a context recorded before a feature was added lacks
// it (kMissing). Plain value, thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "core/schema.h"

namespace bblib {

struct Context {
  static constexpr int kMissing = -1;
  std::vector<int> bins;  // one per schema state feature, kMissing where the context lacks it

  // Discretizes raw values (one per schema state feature; NaN marks a missing value).
  static Context Discretize(const Schema& schema, const std::vector<double>& values);

  bool Has(std::size_t feature) const { return feature < bins.size() && bins[feature] >= 0; }
  // Reference value (bin center) of a feature the context has.
  double Value(const Schema& schema, std::size_t feature) const;
  // Stable text key, by feature name and sorted: "roughness=1;slope_x=8;..." (missing left out).
  std::string Key(const Schema& schema) const;
  // Lexicographic order on bins in schema order (missing sorts first): the query's tie-break.
  bool operator<(const Context& other) const { return bins < other.bins; }
  bool operator==(const Context&) const = default;
};

}  // namespace bblib
