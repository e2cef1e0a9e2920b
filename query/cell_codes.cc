#include "query/cell_codes.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>


#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define BBLIB_CELL_AVX2 1
#endif

namespace bblib::query {
namespace {

constexpr std::uint32_t kCells = 15;  // codes 0..14; kMissingCell marks a missing value

void Put(std::uint8_t* column, std::uint32_t slot, std::uint8_t code) {
  std::uint8_t& byte = column[slot / 32 * 16 + slot % 16];
  if (slot % 32 < 16) {
    byte = static_cast<std::uint8_t>((byte & 0xF0) | code);
  } else {
    byte = static_cast<std::uint8_t>((byte & 0x0F) | (code << 4));
  }
}

std::uint8_t Get(const std::uint8_t* column, std::uint32_t slot) {
  const std::uint8_t byte = column[slot / 32 * 16 + slot % 16];
  return slot % 32 < 16 ? byte & 0x0F : byte >> 4;
}

// x / unit rounded down to a byte, saturating: a lower bound of x in units (the factor covers
// the rounding of the division).
std::uint8_t Units(double x, double unit) {
  const double units = std::floor(x / unit * (1 - 1e-12));
  return static_cast<std::uint8_t>(std::clamp(units, 0.0, 255.0));
}

// Sums the tables' entries of each slot: `columns[0..state)` with `luts[0..state)` into the
// state sums, the rest into the task sums, 32 slots per chunk, and sets bit i of masks[k] where
// slot 32k + i has both sums <= kCellLimit and their (saturated) sum <= sum_limit (sums
// saturate at 255).
void SumsPortable(const std::uint8_t* const* columns, const std::uint8_t (*luts)[16],
                  std::size_t state, std::size_t total, std::size_t chunks, unsigned sum_limit,
                  std::uint32_t* masks, std::uint8_t* state_sums, std::uint8_t* task_sums) {
  for (std::size_t k = 0; k < chunks; ++k) {
    std::uint32_t mask = 0;
    for (std::uint32_t i = 0; i < 32; ++i) {
      const auto slot = static_cast<std::uint32_t>(k * 32 + i);
      unsigned sums[2] = {0, 0};
      for (std::size_t a = 0; a < total; ++a) {
        unsigned& sum = sums[a < state ? 0 : 1];
        sum = std::min(255u, sum + luts[a][Get(columns[a], slot)]);
      }
      state_sums[slot] = static_cast<std::uint8_t>(sums[0]);
      task_sums[slot] = static_cast<std::uint8_t>(sums[1]);
      if (sums[0] <= kCellLimit && sums[1] <= kCellLimit &&
          std::min(255u, sums[0] + sums[1]) <= sum_limit) {
        mask |= 1u << i;
      }
    }
    masks[k] = mask;
  }
}

#ifdef BBLIB_CELL_AVX2
// Bit i set where byte i has s <= limit, t <= limit and the saturated s + t <= both_limit.
__attribute__((target("avx2"), always_inline)) inline std::uint32_t PassMask(
    __m256i s, __m256i t, __m256i limit, __m256i both_limit) {
  const __m256i ok_state = _mm256_cmpeq_epi8(_mm256_min_epu8(s, limit), s);
  const __m256i ok_task = _mm256_cmpeq_epi8(_mm256_min_epu8(t, limit), t);
  const __m256i both = _mm256_adds_epu8(s, t);
  const __m256i ok_both = _mm256_cmpeq_epi8(_mm256_min_epu8(both, both_limit), both);
  return static_cast<std::uint32_t>(
      _mm256_movemask_epi8(_mm256_and_si256(_mm256_and_si256(ok_state, ok_task), ok_both)));
}

// The same with AVX2, two chunks (64 slots) per step: a 32-byte load holds both chunks' codes
// of a feature, its low nibbles index one vpshufb into the feature's table (repeated in both
// 128-bit lanes) and its high nibbles another. The state and task sums stay in registers (one
// loop over the state features, one over the task features).
__attribute__((target("avx2"))) void SumsAvx2(const std::uint8_t* const* columns,
                                              const std::uint8_t (*luts)[16], std::size_t state,
                                              std::size_t total, std::size_t chunks,
                                              unsigned sum_limit, std::uint32_t* masks,
                                              std::uint8_t* state_sums, std::uint8_t* task_sums) {
  const __m256i low = _mm256_set1_epi8(0x0F);
  const __m256i limit = _mm256_set1_epi8(static_cast<char>(kCellLimit));
  const __m256i both_limit = _mm256_set1_epi8(static_cast<char>(sum_limit));
  for (std::size_t k = 0; k < chunks; k += 2) {
    const bool pair = k + 1 < chunks;
    // lo: slots 32k + i and 32k + 32 + i (i < 16); hi: slots 32k + 16 + i and 32k + 48 + i.
    __m256i sums_lo[2] = {_mm256_setzero_si256(), _mm256_setzero_si256()};
    __m256i sums_hi[2] = {_mm256_setzero_si256(), _mm256_setzero_si256()};
    for (int part = 0; part < 2; ++part) {
      __m256i s_lo = _mm256_setzero_si256(), s_hi = _mm256_setzero_si256();
      for (std::size_t a = part == 0 ? 0 : state; a < (part == 0 ? state : total); ++a) {
        const std::uint8_t* at = columns[a] + k * 16;
        const __m256i packed =
            pair ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(at))
                 : _mm256_zextsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(at)));
        const __m256i table = _mm256_broadcastsi128_si256(
            _mm_loadu_si128(reinterpret_cast<const __m128i*>(luts[a])));
        s_lo = _mm256_adds_epu8(s_lo, _mm256_shuffle_epi8(table, _mm256_and_si256(packed, low)));
        s_hi = _mm256_adds_epu8(
            s_hi, _mm256_shuffle_epi8(table, _mm256_and_si256(_mm256_srli_epi16(packed, 4), low)));
      }
      sums_lo[part] = s_lo;
      sums_hi[part] = s_hi;
    }
    const std::uint32_t mask_lo = PassMask(sums_lo[0], sums_lo[1], limit, both_limit);
    const std::uint32_t mask_hi = PassMask(sums_hi[0], sums_hi[1], limit, both_limit);
    masks[k] = (mask_lo & 0xFFFFu) | (mask_hi << 16);
    if (pair) masks[k + 1] = (mask_lo >> 16) | (mask_hi & 0xFFFF0000u);
    if ((mask_lo | mask_hi) != 0) {
      std::uint8_t* out[2] = {state_sums + k * 32, task_sums + k * 32};
      for (int part = 0; part < 2; ++part) {
        // Slot order: the low 128-bit halves are chunk k, the high ones chunk k + 1.
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[part]),
                            _mm256_permute2x128_si256(sums_lo[part], sums_hi[part], 0x20));
        if (pair) {
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[part] + 32),
                              _mm256_permute2x128_si256(sums_lo[part], sums_hi[part], 0x31));
        }
      }
    }
  }
}

bool HasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

}  // namespace

void EncodeCells(const std::vector<Slot>& slots,
                 const std::vector<PerformanceFeature>& performance, Block& block) {
  const std::size_t features = block.state_features;
  const std::size_t header = CodeHeaderBytes(features);
  const std::size_t column_bytes = CodeColumnBytes(block.capacity);
  block.codes.assign(header + (features + performance.size()) * column_bytes, 0);
  const auto size = static_cast<std::uint32_t>(slots.size());
  for (std::size_t f = 0; f < features; ++f) {
    std::int32_t lo = std::numeric_limits<std::int32_t>::max(), hi = -1;
    for (const Slot& slot : slots) {
      if (slot.bins[f] >= 0) {
        lo = std::min(lo, slot.bins[f]);
        hi = std::max(hi, slot.bins[f]);
      }
    }
    std::int32_t base = 0, width = 1;
    if (hi >= 0) {
      base = lo;
      width = (hi - lo + static_cast<std::int32_t>(kCells)) / static_cast<std::int32_t>(kCells);
    }
    std::memcpy(block.codes.data() + f * 8, &base, 4);
    std::memcpy(block.codes.data() + f * 8 + 4, &width, 4);
    std::uint8_t* column = block.codes.data() + header + f * column_bytes;
    for (std::uint32_t j = 0; j < size; ++j) {
      const int bin = slots[j].bins[f];
      Put(column, j, bin < 0 ? kMissingCell : static_cast<std::uint8_t>((bin - base) / width));
    }
  }
  for (std::size_t p = 0; p < performance.size(); ++p) {
    std::uint8_t* column = block.codes.data() + header + (features + p) * column_bytes;
    for (std::uint32_t j = 0; j < size; ++j) {
      const FeatureStats& stats = slots[j].stats[p];
      std::uint8_t code = kMissingCell;
      if (!stats.empty()) {
        const double v = performance[p].Normalize(stats.mean);
        code = v < 0 ? 0
               : v >= 1 ? static_cast<std::uint8_t>(kCells - 1)
                        : static_cast<std::uint8_t>(std::min<double>(kCells - 1, std::floor(v * kCells)));
      }
      Put(column, j, code);
    }
  }
}

bool CellFilter::Prepare(const PreparedQuery& query,
                         const std::vector<std::vector<double>>& normalized,
                         std::size_t state_features, double cut) {
  if (!(cut > 0) || query.state_features.empty()) return false;
  features_ = state_features;
  state_unit_ = task_unit_ = (1 - cut) / kCellLimit;
  // (1 - x)(1 - y) >= cut with x, y <= 1 - cut gives x + y <= (1 - cut)(2 - cut): in units,
  // a + b <= kCellLimit (2 - cut) (+1 for the rounding of this bound).
  sum_limit_ = static_cast<unsigned>(
      std::min(255.0, std::floor(kCellLimit * (2 - cut)) + 1));
  state_active_ = query.state_features.size();
  columns_.assign(query.state_features.begin(), query.state_features.end());
  state_units_.resize(state_active_);
  state_missing_.resize(state_active_);
  for (std::size_t a = 0; a < state_active_; ++a) {
    // Per bin w_a / sum w * (q_a - x_bin)^2 (SPEC section 4 eq. 1), in units, rounded down.
    const std::size_t f = query.state_features[a];
    const double weight = query.state_weights[a] / query.state_weight_sum;
    auto& units = state_units_[a];
    units.assign(normalized[f].size() + 16, 255);
    for (std::size_t bin = 0; bin < normalized[f].size(); ++bin) {
      const double d = query.state_targets[a] - normalized[f][bin];
      units[bin] = Units(weight * d * d, state_unit_);
    }
    state_missing_[a] = Units(weight * query.missing_error, state_unit_);
  }
  task_luts_.resize(query.task_features.size());
  for (std::size_t a = 0; a < query.task_features.size(); ++a) {
    // Per cell the squared distance from the target to the cell's interval (eq. 4), widened
    // by 1e-9 for the rounding of floor(15 v).
    columns_.push_back(state_features + query.task_features[a]);
    const double weight = query.task_weights[a] / query.task_weight_sum;
    const double target = query.task_targets[a];
    for (std::uint32_t c = 0; c < kCells; ++c) {
      const double lo = c == 0 ? -std::numeric_limits<double>::infinity() : c / 15.0 - 1e-9;
      const double hi =
          c == kCells - 1 ? std::numeric_limits<double>::infinity() : (c + 1) / 15.0 + 1e-9;
      const double d = std::max({0.0, lo - target, target - hi});
      task_luts_[a][c] = Units(weight * d * d, task_unit_);
    }
    task_luts_[a][kMissingCell] = Units(weight * query.missing_error, task_unit_);
  }
  return true;
}

void CellFilter::BlockTables(const BlockRef& block, std::uint8_t (*luts)[16]) const {
  for (std::size_t a = 0; a < state_active_; ++a) {
    const std::size_t f = columns_[a];
    std::int32_t base, width;
    std::memcpy(&base, block.codes + f * 8, 4);
    std::memcpy(&width, block.codes + f * 8 + 4, 4);
    const std::uint8_t* units = state_units_[a].data();
    const std::size_t bins = state_units_[a].size() - 16;
    if (width == 1) {
      // One 16-byte store (units has 16 entries of padding): the kernel's 16-byte load of the
      // table then forwards from it (a 15-byte copy plus a byte store made every load stall).
#ifdef BBLIB_CELL_AVX2
      const __m128i cells = _mm_loadu_si128(reinterpret_cast<const __m128i*>(units + base));
      const __m128i keep = _mm_srli_si128(_mm_set1_epi8(-1), 1);  // bytes 0..14
      const __m128i missing =
          _mm_slli_si128(_mm_cvtsi32_si128(state_missing_[a]), 15);  // byte 15
      _mm_storeu_si128(reinterpret_cast<__m128i*>(luts[a]),
                       _mm_or_si128(_mm_and_si128(cells, keep), missing));
      continue;
#else
      std::memcpy(luts[a], units + base, 15);
#endif
    } else {
      // A cell of several bins: the smallest of its bins' units.
      for (std::uint32_t c = 0; c < kCells; ++c) {
        std::uint8_t least = 255;
        const std::size_t first = static_cast<std::size_t>(base) + std::size_t{c} * static_cast<std::size_t>(width);
        for (std::size_t bin = first; bin < std::min(bins, first + static_cast<std::size_t>(width)); ++bin) {
          least = std::min(least, units[bin]);
        }
        luts[a][c] = least;
      }
    }
    luts[a][kMissingCell] = state_missing_[a];
  }
}

void CellFilter::Candidates(const BlockRef& block, std::uint32_t size,
                            std::vector<CellCandidate>& out, bool portable) const {
  thread_local std::vector<std::array<std::uint8_t, 16>> luts;
  thread_local std::vector<const std::uint8_t*> columns;
  const std::size_t total = columns_.size();
  luts.resize(total);
  columns.resize(total);
  auto* tables = reinterpret_cast<std::uint8_t(*)[16]>(luts.data());
  BlockTables(block, tables);
  for (std::size_t a = state_active_; a < total; ++a) luts[a] = task_luts_[a - state_active_];
  const std::size_t header = CodeHeaderBytes(features_);
  const std::size_t column_bytes = CodeColumnBytes(block.capacity);
  for (std::size_t a = 0; a < total; ++a) {
    columns[a] = block.codes + header + columns_[a] * column_bytes;
  }
  const std::size_t chunks = column_bytes / 16;
  thread_local std::vector<std::uint32_t> mask_words;
  thread_local std::vector<std::uint8_t> sum_bytes;
  mask_words.resize(chunks);
  sum_bytes.resize(chunks * 64);
  std::uint32_t* masks = mask_words.data();
  std::uint8_t* state_sums = sum_bytes.data();
  std::uint8_t* task_sums = sum_bytes.data() + chunks * 32;
  (void)portable;
#ifdef BBLIB_CELL_AVX2
  if (!portable && HasAvx2()) {
    SumsAvx2(columns.data(), tables, state_active_, total, chunks, sum_limit_, masks, state_sums,
             task_sums);
  } else
#endif
  {
    SumsPortable(columns.data(), tables, state_active_, total, chunks, sum_limit_, masks,
                 state_sums, task_sums);
  }
  for (std::size_t k = 0; k < chunks; ++k) {
    for (std::uint32_t mask = masks[k]; mask != 0; mask &= mask - 1) {
      const auto slot = static_cast<std::uint32_t>(k * 32 + static_cast<std::uint32_t>(__builtin_ctz(mask)));
      if (slot >= size) break;
      // Sim <= max(Sim^State, 0) * max(Sim^Task, 0) with each bounded by its units.
      const double state = std::max(0.0, 1.0 - state_sums[slot] * state_unit_);
      const double task = std::max(0.0, 1.0 - task_sums[slot] * task_unit_);
      out.push_back({slot, static_cast<float>(state * task + 1e-6)});
    }
  }
}

void CellFilter::Prefetch(const BlockRef& block) const {
  const std::size_t header = CodeHeaderBytes(features_);
  const std::size_t column_bytes = CodeColumnBytes(block.capacity);
  __builtin_prefetch(block.codes);
  for (std::size_t column : columns_) {
    const std::uint8_t* at = block.codes + header + column * column_bytes;
    for (std::size_t line = 0; line < column_bytes; line += 64) __builtin_prefetch(at + line);
  }
}

}  // namespace bblib::query
