#include "query/scan.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

namespace bblib::query {
namespace {

// Four floats in one SSE register, loaded and stored unaligned.
using V4 = float __attribute__((vector_size(16)));
V4 Load(const float* p) {
  V4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
void Store(float* p, V4 v) { std::memcpy(p, &v, sizeof(v)); }

}  // namespace

void ScanBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query,
               float* __restrict out) {
  const std::size_t capacity = block.capacity;  // size_t indices: affine for the vectorizer
  const std::size_t active = query.state_features.size();
  const float missing = static_cast<float>(query.missing_error);
  const float* __restrict state = block.state;

  // Sim_e = 1 - sum_a w_a (q_a - x_a)^2 with normalized weights (SPEC section 4 eq. 1), four
  // slots per vector (GCC vector extensions: SSE on any x86-64); a stored kMissingValue gives
  // e >= 49 > 4 and is replaced by the policy's error with a blend, not a branch.
  const V4 one = {1, 1, 1, 1}, four = {4, 4, 4, 4};
  const V4 missing_v = {missing, missing, missing, missing};
  for (std::size_t j = 0; j < capacity; j += 4) {
    V4 acc = {0, 0, 0, 0};
    for (std::size_t a = 0; a < active; ++a) {
      const float q = query.scan_targets[a];
      const float w = query.scan_weights[a];
      const V4 qv = {q, q, q, q}, wv = {w, w, w, w};
      V4 d = qv - Load(state + query.state_features[a] * capacity + j);
      V4 e = d * d;
      e = e > four ? missing_v : e;
      acc += wv * e;
    }
    Store(out + j, one - acc);
  }

  // Setup filter, only when some setup is not admitted.
  if (!query.all_admitted) {
    for (std::uint32_t j = 0; j < meta.size; ++j) {
      out[j] = query.admitted[meta.setup[j]] ? out[j] : -1.0f;
    }
  }
}

float BlockUpperBound(const float* box, std::size_t features, const PreparedQuery& query) {
  // 1 - sum_a w_a min_j e_a(j) >= max_j Sim_e(j), since each term is bounded separately.
  const float missing = static_cast<float>(query.missing_error);
  float sum = 0;
  for (std::size_t a = 0; a < query.state_features.size(); ++a) {
    std::size_t f = query.state_features[a];
    float q = query.scan_targets[a];
    float lower = 2.0f;  // no value present: only the missing error counts
    const float lo = box[f], hi = box[features + f];
    if (lo <= hi) {
      float d = std::max({0.0f, lo - q, q - hi});
      lower = d * d;
    }
    if (box[2 * features + f] != 0.0f) lower = std::min(lower, missing);
    sum += query.scan_weights[a] * lower;
  }
  return 1.0f - sum;
}

float TaskBound(const Block& block, const PreparedQuery& query, std::uint32_t begin,
                std::uint32_t end, float state_bound, const float* sims) {
  // Sim^Task_e = 1 - sum_a w_a (p_a - p_a^e)^2 (SPEC section 4 eq. 4), fp32, max over the slots
  // that may tie for e_max (kStateTie = 1e-6 plus the scan's rounding on both sides).
  const std::size_t active = query.task_features.size();
  if (active == 0) return 1.0f;
  const float missing = static_cast<float>(query.missing_error);
  const float window = state_bound - static_cast<float>(1e-6 + 2 * kScanSlack);
  float best = -1.0f;
  for (std::uint32_t j = begin; j < end; ++j) {
    if (sims[j] < window) continue;
    float sum = 0;
    for (std::size_t a = 0; a < active; ++a) {
      float d = query.scan_task_targets[a] - block.task[query.task_features[a] * block.capacity + j];
      float e = d * d;
      sum += query.scan_task_weights[a] * (e > 4.0f ? missing : e);
    }
    best = std::max(best, 1.0f - sum);
  }
  return best;
}

void PrefetchBlock(const BlockRef& block, const PreparedQuery& query) {
  for (std::size_t f : query.state_features) {
    const float* column = block.state + f * block.capacity;
    for (std::uint32_t j = 0; j < block.capacity; j += 16) __builtin_prefetch(column + j);
  }
  __builtin_prefetch(block.offsets);
}

}  // namespace bblib::query
