// The fp32 kernels of the scan: Sim_e of every slot of a block, and an upper bound of Sim_e over
// a block from its bounding box. Branch-free fixed-width inner loops that the compiler
// vectorizes (this file is built with -O3). Internal to query/; thread-safe.
#pragma once

#include "query/block.h"
#include "query/prepared_query.h"
#include "query/snapshot.h"

namespace bblib::query {

// Bound on the fp32 rounding of the scan: |scan Sim_e - exact Sim_e| < kScanSlack.
inline constexpr double kScanSlack = 1e-5;

// out[j] = 1 - sum_a w_a e_a(j) for j < block.capacity, where w_a = weight / sum of weights and
// e_a(j) = (q_a - x_a(j))^2, or the missing error where the slot lacks the feature. Slots whose
// setup is not admitted get -1. Returns max_j out[j] (padding included): an upper bound of the
// block's Sim_e.
float ScanBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query, float* out);

// Upper bounds of the Sim of every configuration of each block, from the blocks' state boxes
// (Snapshot::boxes()): S + kScanSlack with S = 1 - sum_a w_a times the squared distance from
// q_a to the box [lo_a, hi_a] (or the missing error, whichever is smaller where some slot lacks
// the feature). `out` has room for block_count() rounded up to kBoxGroup.
void BlockUpperBounds(const Snapshot& snapshot, const PreparedQuery& query, float* out);

// Writes to `bounds`, for each slot, from its scan Sim_e in `sims` (as ScanBlock left them),
// an upper bound of the Sim its configuration can have when that slot is e_max: (max(Sim_e, 0) + kScanSlack) *
// (max(Sim^Task_e, 0) + kScanSlack), -1 for slots the setup filter rejected. A configuration's
// Sim is at most the maximum over its slots. Returns the block's maximum.
float TaskScan(const Block& block, const PreparedQuery& query, const float* sims,
               float* bounds);

// Hints the hardware to fetch the block's state columns that the query reads, and with `task`
// its task columns (worth it only where the block will likely pass the state bound: the full
// scan would read about twice the bytes).
void PrefetchBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query,
                   bool task);

}  // namespace bblib::query
