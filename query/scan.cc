#include "query/scan.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <vector>

namespace bblib::query {
// The scan is compiled for the widest vector unit the CPU has, chosen once at load time (GCC
// function multiversioning through an ifunc): AVX-512 and AVX2 where present, SSE2 on any
// x86-64. The clones differ only in fp32 rounding of the scan (FMA contraction), which
// kScanSlack covers; the exact phase in double decides the answer, so answers do not depend on
// the CPU.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(BBLIB_NO_CLONES)
#define BBLIB_SCAN_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define BBLIB_SCAN_CLONES
#endif

// Sixteen floats (one kLane) as a GCC generic vector: one AVX-512 register, two AVX2 or four
// SSE registers, whichever the clone is compiled for. Loaded and stored unaligned.
using V16 = float __attribute__((vector_size(64)));
static_assert(sizeof(V16) == kLane * sizeof(float));
using U16 = std::uint16_t __attribute__((vector_size(32)));  // sixteen box values

BBLIB_SCAN_CLONES
float ScanBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query,
                float* __restrict out, const float* lane_bounds, float cut) {
  const std::size_t capacity = block.capacity;  // a multiple of kLane
  const std::size_t active = query.state_features.size();
  const float missing = static_cast<float>(query.missing_error);
  const float* __restrict state = block.state;

  // Sim_e = 1 - sum_a w_a (q_a - x_a)^2 with normalized weights (SPEC section 4 eq. 1), kLane
  // slots per step; a stored kMissingValue gives e >= 49 > 4 and is replaced by the policy's
  // error with a blend, not a branch. The block's maximum (padding repeats the last slot) is
  // kept per lane and reduced at the end.
  const V16 zero = {}, one = zero + 1.0f, four = zero + 4.0f, missing_v = zero + missing;
  V16 best_v = zero - 1.0f;
  for (std::size_t j = 0; j < capacity; j += kLane) {
    if (lane_bounds != nullptr && lane_bounds[j / kLane] < cut) {
      const V16 skipped = zero - 1.0f;
      std::memcpy(out + j, &skipped, sizeof(skipped));
      continue;
    }
    V16 acc = zero;
    for (std::size_t a = 0; a < active; ++a) {
      V16 x;
      std::memcpy(&x, state + query.state_features[a] * capacity + j, sizeof(x));
      const V16 d = (zero + query.scan_targets[a]) - x;
      const V16 e = d * d;
      acc += (zero + query.scan_weights[a]) * (e > four ? missing_v : e);
    }
    const V16 sim = one - acc;
    std::memcpy(out + j, &sim, sizeof(sim));
    best_v = best_v > sim ? best_v : sim;
  }

  // Setup filter, only when some setup is not admitted (rare: a scalar pass).
  float best = -1.0f;
  if (!query.all_admitted) {
    for (std::size_t j = 0; j < capacity; ++j) {
      const bool admitted = j < meta.size && query.admitted[meta.setup[j]];
      out[j] = admitted ? out[j] : -1.0f;
      best = std::max(best, out[j]);
    }
    return best;
  }
  for (std::uint32_t l = 0; l < kLane; ++l) best = std::max(best, best_v[l]);
  return best;
}

namespace {

// Sixteen bytes as floats (a loop the vectorizer turns into one widening conversion; GCC 12's
// __builtin_convertvector from bytes does it element by element).
// Writes to `out` (a vector return would change the ABI between clones).
inline __attribute__((always_inline)) void Widen(const std::uint8_t* bytes, float* out) {
  for (std::uint32_t l = 0; l < kLane; ++l) out[l] = static_cast<float>(bytes[l]);
}

// 1 - sum_a w_a min_j e_a(j) over the boxes of one group of kBoxGroup blocks: each term is
// bounded separately, so this bounds max_j of 1 - sum_a w_a e_a(j). A feature no slot has
// (lo > hi) can only cost the missing error; 2 stands for "no value present" before that.
// Inlined into each clone of BoxUpperBounds.
// Writes the kBoxGroup bounds to `out` (a vector return would change the ABI between clones).
inline __attribute__((always_inline)) void GroupBound(const std::uint16_t* group,
                                                      std::size_t features,
                                                      const std::vector<std::size_t>& active,
                                                      const std::vector<float>& targets,
                                                      const std::vector<float>& weights,
                                                      float missing, float* out) {
  const V16 zero = {}, two = zero + 2.0f, missing_v = zero + missing;
  const V16 scale = zero + 1.0f / kBoxScale;
  V16 sum = zero;
  for (std::size_t a = 0; a < active.size(); ++a) {
    const std::size_t f = active[a];
    // (BoxLo and BoxHi rounded outward by more than the fp32 rounding of this product.)
    U16 lo_q, hi_q, missing_q;
    std::memcpy(&lo_q, group + f * kBoxGroup, sizeof(lo_q));
    std::memcpy(&hi_q, group + (features + f) * kBoxGroup, sizeof(hi_q));
    std::memcpy(&missing_q, group + (2 * features + f) * kBoxGroup, sizeof(missing_q));
    const V16 lo = __builtin_convertvector(lo_q, V16) * scale;
    const V16 hi = __builtin_convertvector(hi_q, V16) * scale;
    const V16 has_missing = __builtin_convertvector(missing_q, V16);
    const V16 q = zero + targets[a];
    V16 d = lo - q > q - hi ? lo - q : q - hi;
    d = d > zero ? d : zero;
    V16 lower = lo <= hi ? d * d : two;
    // Where some slot lacks the feature (has_missing 1) the error can be the missing one: a
    // min with missing + 4 (> any box error) where none does, arithmetic rather than a mask.
    const V16 alternative = missing_v + ((zero + 1.0f) - has_missing) * (zero + 4.0f);
    lower = lower < alternative ? lower : alternative;
    sum += (zero + weights[a]) * lower;
  }
  const V16 bound = (zero + 1.0f) - sum;
  std::memcpy(out, &bound, sizeof(bound));
}

}  // namespace

BBLIB_SCAN_CLONES
void BoxUpperBounds(const std::uint16_t* boxes, std::size_t groups, std::size_t features,
                    const PreparedQuery& query, float* out) {
  // Sim = Sim_e * Sim^Task_e <= Sim_e <= S + slack for every configuration of the box's
  // evaluations (S from the box), one group of kBoxGroup boxes per step. (Task boxes were
  // tried: their ranges span the whole space and pruned nothing more.)
  static_assert(kBoxGroup == kLane);
  const float missing = static_cast<float>(query.missing_error);
  const V16 slack = V16{} + static_cast<float>(kScanSlack);
  for (std::size_t g = 0; g < groups; ++g) {
    V16 s;
    GroupBound(boxes + g * 3 * features * kBoxGroup, features, query.state_features,
               query.scan_targets, query.scan_weights, missing, reinterpret_cast<float*>(&s));
    s += slack;
    std::memcpy(out + g * kBoxGroup, &s, sizeof(s));
  }
}

BBLIB_SCAN_CLONES
float LaneUpperBounds(const BlockRef& block, const PreparedQuery& query, std::size_t features,
                      float* out) {
  // The same bound as GroupBound's, on the quantized lane boxes of one block: each box is
  // widened outward by more than the fp32 rounding of value / 255, so it bounds every slot.
  const float missing = static_cast<float>(query.missing_error);
  const V16 zero = {}, two = zero + 2.0f, missing_v = zero + missing;
  const V16 scale = zero + 1.0f / 255.0f;
  const V16 slack = zero + static_cast<float>(kScanSlack);
  V16 best_v = zero - 2.0f;
  for (std::size_t g = 0; g < block.lane_groups; ++g) {
    const LaneBoxLine* lines = block.lane_boxes + g * features;
    V16 sum = zero;
    for (std::size_t a = 0; a < query.state_features.size(); ++a) {
      const LaneBoxLine& line = lines[query.state_features[a]];
      V16 lo, hi, has_missing;
      Widen(line.lo, reinterpret_cast<float*>(&lo));
      Widen(line.hi, reinterpret_cast<float*>(&hi));
      Widen(line.missing, reinterpret_cast<float*>(&has_missing));
      lo *= scale;
      hi *= scale;
      const V16 q = zero + query.scan_targets[a];
      V16 d = lo - q > q - hi ? lo - q : q - hi;
      d = d > zero ? d : zero;
      V16 lower = lo <= hi ? d * d : two;
      // Where some slot lacks the feature (has_missing 1) the error can be the missing one: a
      // min with missing + 4 (> any box error) where none does, arithmetic rather than a mask.
      const V16 alternative = missing_v + ((zero + 1.0f) - has_missing) * (zero + 4.0f);
      lower = lower < alternative ? lower : alternative;
      sum += (zero + query.scan_weights[a]) * lower;
    }
    const V16 bound = (zero + 1.0f) - sum + slack;
    std::memcpy(out + g * kLane, &bound, sizeof(bound));
    best_v = best_v > bound ? best_v : bound;
  }
  float best = -2.0f;
  for (std::uint32_t l = 0; l < kLane; ++l) best = std::max(best, best_v[l]);
  return best;
}

BBLIB_SCAN_CLONES
float TaskScan(const BlockRef& block, const PreparedQuery& query, const float* __restrict sims,
               float* __restrict bounds, const float* lane_bounds, float cut) {
  // Sim^Task_e = 1 - sum_a w_a (p_a - p_a^e)^2 (SPEC section 4 eq. 4) in fp32, then the
  // product bound (max(Sim_e, 0) + slack) * (max(Sim^Task_e, 0) + slack) per slot: a
  // configuration's Sim is Sim_e * Sim^Task_e of one of its slots (e_max), so the maximum of
  // these over its slots bounds it. Slots the setup filter rejected (-1) stay -1.
  const std::size_t capacity = block.capacity;
  const std::size_t active = query.task_features.size();
  const float missing = static_cast<float>(query.missing_error);
  const float slack = static_cast<float>(kScanSlack);
  const float* __restrict task = block.task;
  const V16 zero = {}, one = zero + 1.0f, four = zero + 4.0f, missing_v = zero + missing;
  const V16 slack_v = zero + slack, rejected = zero - 0.5f;
  V16 best_v = zero - 1.0f;
  for (std::size_t j = 0; j < capacity; j += kLane) {
    if (lane_bounds != nullptr && lane_bounds[j / kLane] < cut) {
      const V16 skipped = zero - 1.0f;
      std::memcpy(bounds + j, &skipped, sizeof(skipped));
      continue;
    }
    V16 acc = zero;
    for (std::size_t a = 0; a < active; ++a) {
      V16 x;
      std::memcpy(&x, task + query.task_features[a] * capacity + j, sizeof(x));
      const V16 d = (zero + query.scan_task_targets[a]) - x;
      const V16 e = d * d;
      acc += (zero + query.scan_task_weights[a]) * (e > four ? missing_v : e);
    }
    V16 t = one - acc;
    t = t > zero ? t : zero;
    V16 s;
    std::memcpy(&s, sims + j, sizeof(s));
    const V16 clipped = s > zero ? s : zero;
    const V16 product = s < rejected ? zero - 1.0f : (clipped + slack_v) * (t + slack_v);
    std::memcpy(bounds + j, &product, sizeof(product));
    best_v = best_v > product ? best_v : product;
  }
  float best = -1.0f;
  for (std::uint32_t l = 0; l < kLane; ++l) best = std::max(best, best_v[l]);
  return best;
}

float ScanValueOfSlot(const float* columns, std::size_t capacity,
                      const std::vector<std::size_t>& features,
                      const std::vector<float>& targets, const std::vector<float>& weights,
                      float missing, std::uint32_t j) {
  float acc = 0.0f;
  for (std::size_t a = 0; a < features.size(); ++a) {
    const float d = targets[a] - columns[features[a] * capacity + j];
    const float e = d * d;
    acc += weights[a] * (e > 4.0f ? missing : e);
  }
  return 1.0f - acc;
}

BBLIB_SCAN_CLONES
float MaxOf(const float* values, std::uint32_t count) {
  V16 best_v = V16{} - 2.0f;
  std::uint32_t j = 0;
  for (; j + kLane <= count; j += kLane) {
    V16 x;
    std::memcpy(&x, values + j, sizeof(x));
    best_v = best_v > x ? best_v : x;
  }
  float best = -2.0f;
  for (std::uint32_t l = 0; l < kLane; ++l) best = std::max(best, best_v[l]);
  for (; j < count; ++j) best = std::max(best, values[j]);
  return best;
}

void PrefetchBlock(const BlockRef& block, const PreparedQuery& query) {
  for (std::size_t f : query.state_features) {
    const float* column = block.state + f * block.capacity;
    for (std::uint32_t j = 0; j < block.capacity; j += kLane) __builtin_prefetch(column + j);
  }
  __builtin_prefetch(block.offsets);
}

void PrefetchLaneBoxes(const BlockRef& block, const PreparedQuery& query, std::size_t features) {
  for (std::size_t g = 0; g < block.lane_groups; ++g) {
    for (std::size_t f : query.state_features) __builtin_prefetch(block.lane_boxes + g * features + f);
  }
  __builtin_prefetch(block.offsets);
}

void PrefetchLanes(const BlockRef& block, const PreparedQuery& query, const float* lane_bounds,
                   float cut) {
  for (std::uint32_t j = 0; j < block.capacity; j += kLane) {
    if (lane_bounds[j / kLane] < cut) continue;
    for (std::size_t f : query.state_features) __builtin_prefetch(block.state + f * block.capacity + j);
    for (std::size_t f : query.task_features) __builtin_prefetch(block.task + f * block.capacity + j);
  }
}

}  // namespace bblib::query
