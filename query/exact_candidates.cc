#include "query/exact_candidates.h"

#include <algorithm>
#include <vector>

#include "query/scan.h"

namespace bblib::query {

float CollectCandidates(const Block& block, std::uint32_t begin, std::uint32_t end,
                        const PreparedQuery& query, const float* scan,
                        std::vector<std::uint32_t>& candidates) {
  const bool prefer_real = query.request->prefer_real;

  // Step 1: admitted evaluations; with prefer_real a sim one yields to a real one of the
  // same context. Slots of a configuration are sorted by bins, so twins are adjacent runs,
  // and each slot carries the setups of its run (Block::context_setups): a slot is decided on
  // its own (`admits`). With more than 63 setups the runs are walked instead.
  // Reads only the block's contiguous per-slot arrays, and keeps the best admitted scan value
  // on the way.
  thread_local std::vector<std::uint8_t> admitted_mask;
  admitted_mask.resize(end - begin);
  const std::uint16_t* setup = block.setup.data();
  const std::uint8_t* admitted_setup = query.admitted.data();
  const std::uint8_t* is_sim = query.is_sim.data();
  float scan_best = -2.0f;
  const float margin = kCandidateMargin;
  const std::uint64_t real_bits = prefer_real ? query.admitted_real_bits : 0;
  const std::uint64_t* run_setups = block.context_setups.data();
  auto admits = [&](std::uint32_t t) {
    const bool yields = is_sim[setup[t]] && (run_setups[t] & real_bits) != 0;
    return admitted_setup[setup[t]] && !yields;
  };
  if (end - begin == 1 && (!prefer_real || query.real_bits_exact)) {
    // A run of one slot (a configuration tried once in each context): what the general paths
    // below compute for it, without their per-run arrays.
    if (!admits(begin)) return scan_best;
    if (scan == nullptr) {
      candidates.push_back(begin);
      return scan_best;
    }
    scan_best = std::max(scan_best, scan[begin]);
    if (scan[begin] >= scan_best - margin) candidates.push_back(begin);
    return scan_best;
  }
  if (scan != nullptr && (!prefer_real || query.real_bits_exact)) {
    // Chunks of kChunk slots: the chunk's maximum scan value first (MaxOf), then the admitted
    // test only in chunks that can hold the best admitted value or a candidate; most slots of
    // a large configuration are in neither.
    constexpr std::uint32_t kChunk = 16;
    const std::uint32_t chunks = (end - begin + kChunk - 1) / kChunk;
    thread_local std::vector<float> chunk_max;
    thread_local std::vector<std::uint8_t> decided;
    chunk_max.assign(chunks, -2.0f);
    decided.assign(chunks, 0);
    for (std::uint32_t c = 0; c < chunks; ++c) {
      const std::uint32_t lo = begin + c * kChunk, hi = std::min(end, lo + kChunk);
      chunk_max[c] = MaxOf(scan + lo, hi - lo);
    }
    auto decide = [&](std::uint32_t c) {
      if (decided[c]) return;
      decided[c] = 1;
      const std::uint32_t lo = begin + c * kChunk, hi = std::min(end, lo + kChunk);
      for (std::uint32_t t = lo; t < hi; ++t) admitted_mask[t - begin] = admits(t);
    };
    for (std::uint32_t c = 0; c < chunks; ++c) {
      if (chunk_max[c] <= scan_best) continue;  // no slot here can raise the best
      decide(c);
      const std::uint32_t lo = begin + c * kChunk, hi = std::min(end, lo + kChunk);
      for (std::uint32_t t = lo; t < hi; ++t) {
        if (admitted_mask[t - begin]) scan_best = std::max(scan_best, scan[t]);
      }
    }
    const float scan_floor = scan_best - margin;
    for (std::uint32_t c = 0; c < chunks; ++c) {
      if (chunk_max[c] < scan_floor) continue;
      decide(c);
      const std::uint32_t lo = begin + c * kChunk, hi = std::min(end, lo + kChunk);
      for (std::uint32_t t = lo; t < hi; ++t) {
        if (admitted_mask[t - begin] && scan[t] >= scan_floor) candidates.push_back(t);
      }
    }
  } else {
    if (!prefer_real || query.real_bits_exact) {
      for (std::uint32_t t = begin; t < end; ++t) {
        const bool admitted = admits(t);
        admitted_mask[t - begin] = admitted;
        if (admitted && scan != nullptr) scan_best = std::max(scan_best, scan[t]);
      }
    } else {
      for (std::uint32_t run = begin; run < end;) {
        std::uint32_t run_end = run + 1;
        while (run_end < end && block.same_context[run_end]) ++run_end;
        bool has_real = false;
        for (std::uint32_t t = run; t < run_end; ++t) {
          has_real = has_real || (admitted_setup[setup[t]] && query.is_real[setup[t]]);
        }
        for (std::uint32_t t = run; t < run_end; ++t) {
          const bool admitted = admitted_setup[setup[t]] && !(has_real && is_sim[setup[t]]);
          admitted_mask[t - begin] = admitted;
          if (admitted && scan != nullptr) scan_best = std::max(scan_best, scan[t]);
        }
        run = run_end;
      }
    }
    // The candidates for e_max: only slots whose scan Sim_e is within the margin of the best
    // admitted scan value can reach best - kStateTie exactly; without `scan` every admitted
    // slot.
    const float scan_floor = scan != nullptr ? scan_best - margin : -2.0f;
    for (std::uint32_t j = begin; j < end; ++j) {
      if (admitted_mask[j - begin] && (scan == nullptr || scan[j] >= scan_floor)) {
        candidates.push_back(j);
      }
    }
  }
  return scan_best;
}

}  // namespace bblib::query
