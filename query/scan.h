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
// With `lane_bounds` (LaneUpperBounds of the block), lanes whose bound is below `cut` are not
// read: their slots get -1, as if the setup filter had rejected them.
float ScanBlock(const BlockRef& block, const Block& meta, const PreparedQuery& query, float* out,
                const float* lane_bounds = nullptr, float cut = 0.0f);

// Upper bounds of Sim_e over each lane of the block (kLane slots), from its lane boxes, like
// BoxUpperBounds (+ kScanSlack). `out` has room for block.lane_groups * kLane floats;
// `features` is the schema's state feature count. Returns the maximum over the lanes.
float LaneUpperBounds(const BlockRef& block, const PreparedQuery& query, std::size_t features,
                      float* out);

// Upper bounds of the Sim of every configuration of each box's evaluations, for `groups`
// groups of kBoxGroup boxes in the BoxAt layout (Snapshot::boxes() for blocks,
// Snapshot::group_boxes() for groups of kBoxGroup blocks): S + kScanSlack with S = 1 - sum_a
// w_a times the squared distance from q_a to the box [lo_a, hi_a] (or the missing error,
// whichever is smaller where some slot lacks the feature). `features` is the schema's state
// feature count; `out` has room for groups * kBoxGroup floats.
void BoxUpperBounds(const std::uint16_t* boxes, std::size_t groups, std::size_t features,
                    const PreparedQuery& query, float* out);

// Writes to `bounds`, for each slot, from its scan Sim_e in `sims` (as ScanBlock left them),
// an upper bound of the Sim its configuration can have when that slot is e_max: (max(Sim_e, 0) + kScanSlack) *
// (max(Sim^Task_e, 0) + kScanSlack), -1 for slots the setup filter rejected. A configuration's
// Sim is at most the maximum over its slots. Returns the block's maximum.
// With `lane_bounds` and `cut` as given to ScanBlock, skipped lanes are not read (bound -1).
float TaskScan(const BlockRef& block, const PreparedQuery& query, const float* sims,
               float* bounds, const float* lane_bounds = nullptr, float cut = 0.0f);

// 1 - sum_a weights[a] e_a for slot j of feature-major `columns` (`capacity` values a
// feature), e_a = (targets[a] - x)^2 of feature features[a], or `missing` where the stored
// value marks it missing: the scan kernels' formula for one slot, in fp32.
float ScanValueOfSlot(const float* columns, std::size_t capacity,
                      const std::vector<std::size_t>& features,
                      const std::vector<float>& targets, const std::vector<float>& weights,
                      float missing, std::uint32_t j);

// Sim^Task_e of slot j in fp32 as TaskScan computes it (within kScanSlack of the exact one).
inline float TaskScanValue(const BlockRef& block, const PreparedQuery& query, std::uint32_t j) {
  return ScanValueOfSlot(block.task, block.capacity, query.task_features,
                         query.scan_task_targets, query.scan_task_weights,
                         static_cast<float>(query.missing_error), j);
}

// max(-2, values[0..count)), sixteen at a time (the per-configuration maxima of scan values and
// product bounds, over configurations of up to thousands of slots).
float MaxOf(const float* values, std::uint32_t count);

// The full scan's prefetch: the block's state columns that the query reads.
void PrefetchBlock(const BlockRef& block, const PreparedQuery& query);

// The pruned scan's prefetches: the lane boxes of the features the query reads (ahead of the
// scan), then the state and task columns of the lanes that pass `cut` (of the block about to
// be scanned).
void PrefetchLaneBoxes(const BlockRef& block, const PreparedQuery& query, std::size_t features);
void PrefetchLanes(const BlockRef& block, const PreparedQuery& query, const float* lane_bounds,
                   float cut);

}  // namespace bblib::query
