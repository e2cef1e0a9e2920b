#include "query/scan.h"

#include <algorithm>
#include <cstddef>

namespace bblib::query {

void ScanBlock(const Block& block, const PreparedQuery& query, float* __restrict out) {
  const std::uint32_t capacity = block.capacity;
  const std::size_t active = query.state_features.size();
  const float missing = static_cast<float>(query.missing_error);
  const float* __restrict state = block.state.data();

  // Sim_e = 1 - sum_a w_a (q_a - x_a)^2 with normalized weights (SPEC section 4 eq. 1), one
  // lane group of kLane slots at a time; a stored kMissingValue gives e >= 49 > 4.
  for (std::uint32_t j0 = 0; j0 < capacity; j0 += kLane) {
    float acc[kLane] = {};
    for (std::size_t a = 0; a < active; ++a) {
      const float* __restrict column = state + query.state_features[a] * capacity + j0;
      const float q = query.scan_targets[a];
      const float w = query.scan_weights[a];
      for (std::uint32_t i = 0; i < kLane; ++i) {
        float d = q - column[i];
        float e = d * d;
        e = e > 4.0f ? missing : e;
        acc[i] += w * e;
      }
    }
    for (std::uint32_t i = 0; i < kLane; ++i) out[j0 + i] = 1.0f - acc[i];
  }

  // Setup filter, only when some setup is not admitted.
  if (!query.all_admitted) {
    for (std::uint32_t j = 0; j < block.size; ++j) {
      out[j] = query.admitted[block.setup[j]] ? out[j] : -1.0f;
    }
  }
}

float BlockUpperBound(const Block& block, const PreparedQuery& query) {
  // 1 - sum_a w_a min_j e_a(j) >= max_j Sim_e(j), since each term is bounded separately.
  const float missing = static_cast<float>(query.missing_error);
  float sum = 0;
  for (std::size_t a = 0; a < query.state_features.size(); ++a) {
    std::size_t f = query.state_features[a];
    float q = query.scan_targets[a];
    float lower = 2.0f;  // no value present: only the missing error counts
    if (block.lo[f] <= block.hi[f]) {
      float d = std::max({0.0f, block.lo[f] - q, q - block.hi[f]});
      lower = d * d;
    }
    if (block.has_missing[f]) lower = std::min(lower, missing);
    sum += query.scan_weights[a] * lower;
  }
  return 1.0f - sum;
}

void PrefetchBlock(const Block& block, const PreparedQuery& query) {
  const float* state = block.state.data();
  for (std::size_t f : query.state_features) {
    const float* column = state + f * block.capacity;
    for (std::uint32_t j = 0; j < block.size; j += 16) __builtin_prefetch(column + j);
  }
}

}  // namespace bblib::query
