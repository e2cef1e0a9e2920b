// One block of a query snapshot: about kBlockSlots evaluations of nearby contexts, stored as a
// structure of arrays. The hot part (normalized fp32 state values, feature-major so that one
// feature of the block's slots is contiguous, plus a bounding box per feature) is what the scan
// reads; the cold part (bins, counts, statistics) is read only for the few configurations that
// the exact phase evaluates. A Block is immutable once built and shared between snapshots.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/schema.h"
#include "core/stats.h"

namespace bblib::query {

// The value stored for a state feature that a context lacks. Normalized values lie in [0, 1],
// so (q - kMissingValue)^2 >= 49 marks the slot as missing without a branch.
inline constexpr float kMissingValue = 8.0f;
// Slots are padded to a multiple of kLane so that the inner loops have a fixed width.
inline constexpr std::uint32_t kLane = 16;

// What the scan reads of a block, held contiguously by the snapshot (no pointer chase).
struct BlockRef {
  const float* state = nullptr;
  const std::uint32_t* offsets = nullptr;
  std::uint32_t capacity = 0;
  std::uint32_t runs = 0;  // configurations in the block
  std::uint64_t setup_bits = 0;
  const float* task = nullptr;        // Block::task (the pruned scan reads these two without
  const struct LaneBoxLine* lane_boxes = nullptr;  // touching the Block: one miss less)
  std::uint32_t lane_groups = 0;
  const std::uint8_t* codes = nullptr;  // Block::codes (query/cell_codes.h)
  std::uint32_t size = 0;               // used slots
};

// One evaluation as the snapshot holds it (the builder's and the updater's unit of work).
struct Slot {
  std::uint32_t config = 0;   // configuration id
  std::vector<int> bins;      // schema state order, -1 where missing (size = state features)
  std::uint16_t setup = 0;    // id in the snapshot's setup table
  std::int64_t n = 0;
  std::int64_t failures = 0;
  std::vector<FeatureStats> stats;  // schema performance order (size = performance features)
};

// The boxes of one state feature over kLane lanes, quantized to 1/255 outward (lo rounded
// down, hi up: the box still contains every value) so that a group of lanes costs one cache line
// a feature. No value present: lo 255 > hi 0. `missing` is 1 where some slot of the lane lacks
// the feature.
struct alignas(64) LaneBoxLine {
  std::uint8_t lo[kLane];
  std::uint8_t hi[kLane];
  std::uint8_t missing[kLane];
  std::uint8_t unused[kLane];
};
static_assert(sizeof(LaneBoxLine) == 64);

struct Block {
  std::uint32_t capacity = 0;  // slots including padding, a multiple of kLane
  std::uint32_t size = 0;      // used slots
  std::size_t state_features = 0;
  // state_features * capacity floats, slot j of feature f at f*capacity+j: in `state`, or
  // packed with other blocks' into `arena` by the snapshot builder (then `state` is empty).
  const float* hot_state = nullptr;
  const std::uint32_t* hot_offsets = nullptr;  // offsets.data() or its packed copy
  std::vector<float> state;
  std::shared_ptr<const void> arena;
  std::vector<float> task;     // performance features * capacity: normalized means, likewise
  std::vector<float> lo, hi;   // per feature, over present values (lo > hi: none present)
  std::vector<std::uint8_t> has_missing;  // per feature: some slot lacks it
  // Bounding boxes of each kLane slots (a lane: one cache line of a feature column), for the
  // pruned scan to skip lanes of a block that passed its block bound: one LaneBoxLine per group
  // of kLane lanes and state feature, at lane_boxes[group * state_features + feature].
  std::vector<LaneBoxLine> lane_boxes;
  std::uint32_t lane_groups() const { return (capacity / kLane + kLane - 1) / kLane; }
  std::vector<std::uint16_t> setup;       // per slot (capacity entries, padding 0)
  std::uint64_t setup_bits = 0;           // bit min(id, 63) for each setup present
  std::vector<std::uint32_t> configs;     // configuration of each run, in block order
  std::vector<std::uint32_t> offsets;     // configs.size() + 1 slot offsets of the runs
  // The run indices sorted by (configuration, run): a configuration's runs in this block by
  // binary search (Runs()).
  std::vector<std::uint32_t> runs_by_config;
  std::vector<std::uint32_t> run_keys;      // configs[runs_by_config[i]]: Runs() reads one array
  std::vector<std::uint32_t> slot_configs;  // the configuration of each slot (size entries)
  // [first, last) into runs_by_config of the runs of `config`.
  std::pair<const std::uint32_t*, const std::uint32_t*> Runs(std::uint32_t config) const;
  // Per slot: 1 where it has the bins of the slot before it (same configuration), so that the
  // runs of one context (prefer_real's twins) are found without comparing bins per query.
  std::vector<std::uint8_t> same_context;
  // Per slot: bit min(setup, 63) of every slot of its context run (its configuration's slots
  // with the same bins), so that prefer_real finds a real twin without walking the run.
  std::vector<std::uint64_t> context_setups;
  // Per slot its bins, slot-major (state_features each, -1 where missing): the exact phase's
  // Sim_e reads one line of the block instead of the slot's own vector.
  std::vector<std::int32_t> slot_bins;
  std::vector<Slot> slots;                // cold data, `size` entries
  // 4-bit cell codes of every slot and feature, for the pruned scan's cell filter
  // (query/cell_codes.h has the layout): a header of each state feature's cells, then one
  // column per state feature and one per performance feature.
  std::vector<std::uint8_t> codes;
  const std::uint8_t* hot_codes = nullptr;  // codes.data() or its packed copy

  // Builds a block from slots in the snapshot's slot order (a configuration's slots of one
  // context adjacent; its runs are the maximal stretches of its consecutive slots).
  // `normalized[f][bin]` is the normalized bin center of state feature f; `performance` gives
  // the ranges that normalize the means.
  static std::shared_ptr<Block> Make(std::vector<Slot> slots,
                                           const std::vector<std::vector<float>>& normalized,
                                           const std::vector<PerformanceFeature>& performance);
};

}  // namespace bblib::query
