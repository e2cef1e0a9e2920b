#include "core/context.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/check.h"

namespace bblib {

Context Context::Discretize(const Schema& schema, const std::vector<double>& values) {
  BBLIB_CHECK(values.size() <= schema.state.size());
  Context context;
  context.bins.assign(schema.state.size(), kMissing);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isnan(values[i])) context.bins[i] = schema.state[i].Bin(values[i]);
  }
  return context;
}

double Context::Value(const Schema& schema, std::size_t feature) const {
  BBLIB_CHECK(Has(feature));
  return schema.state[feature].BinCenter(bins[feature]);
}

std::string Context::Key(const Schema& schema) const {
  std::vector<std::pair<std::string, int>> parts;
  for (std::size_t i = 0; i < bins.size() && i < schema.state.size(); ++i) {
    if (bins[i] >= 0) parts.emplace_back(schema.state[i].name, bins[i]);
  }
  std::sort(parts.begin(), parts.end());
  std::string key;
  for (const auto& [name, bin] : parts) {
    if (!key.empty()) key.push_back(';');
    key += name + "=" + std::to_string(bin);
  }
  return key;
}

}  // namespace bblib
