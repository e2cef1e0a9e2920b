// The fp32 kernels of the scan: Sim_e of every slot of a block, and an upper bound of Sim_e over
// a block from its bounding box. Branch-free fixed-width inner loops that the compiler
// vectorizes (this file is built with -O3). Internal to query/; thread-safe.
#pragma once

#include "query/block.h"
#include "query/prepared_query.h"

namespace bblib::query {

// Bound on the fp32 rounding of the scan: |scan Sim_e - exact Sim_e| < kScanSlack.
inline constexpr double kScanSlack = 1e-5;

// out[j] = 1 - sum_a w_a e_a(j) for j < block.capacity, where w_a = weight / sum of weights and
// e_a(j) = (q_a - x_a(j))^2, or the missing error where the slot lacks the feature. Slots whose
// setup is not admitted get -1.
void ScanBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query, float* out);

// An upper bound of Sim_e over the block's slots: the squared distance from q_a to the box
// [lo_a, hi_a] of `box` (Snapshot::boxes()) (or the missing error, whichever is smaller where some slot lacks the feature).
float BlockUpperBound(const float* box, std::size_t features, const PreparedQuery& query);

// An upper bound of Sim^Task over the configuration's slots [begin, end) that can be its e_max:
// those whose scan Sim_e is within the tie window (plus twice the slack) of `state_bound`.
// 1 when no task feature counts.
float TaskBound(const Block& block, const PreparedQuery& query, std::uint32_t begin,
                std::uint32_t end, float state_bound, const float* sims);

// Hints the hardware to fetch the block's state columns that the query reads.
void PrefetchBlock(const BlockRef& block, const PreparedQuery& query);

}  // namespace bblib::query
