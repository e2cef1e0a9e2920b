// The immutable in-memory snapshot of one case base that queries run on (docs/query.md).
//
// Built from core values only (the schema, the configurations, the behaviors they name and the
// evaluations), it holds the evaluations in Blocks (query/block.h) ordered along a Morton curve
// of each evaluation's own context, so that a block holds evaluations of nearby contexts and its
// bounding box is tight; a configuration's evaluations may lie in several blocks (its runs),
// and config_blocks() lists them. Apply() produces the next snapshot from this one and a batch
// of updated evaluations and new or changed configurations, sharing every block and
// per-configuration chunk it does not touch: an experience costs the copy of one block plus
// O(blocks) pointers.
//
//   auto snapshot = Snapshot::Build(schema, configurations, behaviors, evaluations);
//   auto next = (*snapshot)->Apply(report.evaluations, {}, {});
//
// Ownership: snapshots are handed out as shared_ptr<const Snapshot>; blocks and chunks are
// shared between generations and freed with the last snapshot that uses them.
// Thread-safety: a Snapshot is immutable, so any number of threads may query it and call
// Apply() on it at once (Apply never modifies `this`). SnapshotHolder publishes the current one.
// Failure: Build and Apply return kUnprocessable for an evaluation naming an unknown
// configuration, a configuration naming an unknown behavior, or a context or statistics that do
// not fit the schema; a failed Apply leaves the snapshot as it was (it is const).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/evaluation.h"
#include "core/schema.h"
#include "core/status.h"
#include "query/block.h"
#include "query/block_list.h"
#include "query/chunked_vector.h"
#include "query/parameters.h"

namespace bblib::query {

// Blocks are filled to kBlockSlots evaluations; an update that grows one past kMaxBlockSlots
// splits it. Blocks are cut only between contexts of a configuration: its evaluations of one
// context (prefer_real's twins) always share a block.
inline constexpr std::uint32_t kBlockSlots = 128;
inline constexpr std::uint32_t kMaxBlockSlots = 256;

// Block bounding boxes are stored in groups of kBoxGroup blocks, feature-major within a group:
// value `kind` (0 lo, 1 hi, 2 missing) of feature f of block b is at BoxAt(b, kind, f).
inline constexpr std::size_t kBoxGroup = 16;
inline std::size_t BoxAt(std::size_t block, std::size_t kind, std::size_t feature,
                         std::size_t features) {
  return ((block / kBoxGroup * 3 + kind) * features + feature) * kBoxGroup + block % kBoxGroup;
}
// Box values are normalized values in [0, 1] quantized to 16 bits outward (lo rounded down, hi
// up, by more than the fp32 rounding of value / kBoxScale), so that the box still holds every
// value: a quarter of the bytes of fp32 lo, hi and flag, which the listing of a pruned query
// reads for thousands of blocks. No value present: lo kBoxScale > hi 0. The missing flag is 0
// or 1.
inline constexpr float kBoxScale = 65535.0f;
inline std::uint16_t BoxLo(float lo, float hi) {
  if (lo > hi) return 65535;
  return static_cast<std::uint16_t>(
      std::clamp(std::floor(static_cast<double>(lo) * kBoxScale - 0.05), 0.0, 65535.0));
}
inline std::uint16_t BoxHi(float lo, float hi) {
  if (lo > hi) return 0;
  return static_cast<std::uint16_t>(
      std::clamp(std::ceil(static_cast<double>(hi) * kBoxScale + 0.05), 0.0, 65535.0));
}

struct PreparedQuery;  // query/prepared_query.h

struct ConfigInfo {
  ConfigurationSpec spec;
  ParameterMap parameters;  // resolved (query/parameters.h)
  std::string layout;       // ParameterLayout(topology, parameters)
};

class Snapshot {
 public:
  static Result<std::shared_ptr<const Snapshot>> Build(
      const Schema& schema, const std::vector<ConfigurationSpec>& configurations,
      const std::vector<Behavior>& behaviors, const std::vector<EvaluationRecord>& evaluations);

  // The next snapshot: `configurations` are added or replace the one of the same name,
  // `behaviors` join the index used to resolve parameters, and each evaluation replaces the one
  // with its (configuration, context, setup), is added when new, or is removed when its n is 0
  // (an evaluation left without contributions). Within one call the last record of a key wins.
  Result<std::shared_ptr<const Snapshot>> Apply(
      const std::vector<EvaluationRecord>& evaluations,
      const std::vector<ConfigurationSpec>& configurations = {},
      const std::vector<Behavior>& behaviors = {}) const;

  const Schema& schema() const { return *schema_; }
  std::size_t evaluation_count() const { return evaluation_count_; }
  std::size_t configuration_count() const { return configs_.size(); }
  std::size_t block_count() const { return blocks_.size(); }
  // How many of this snapshot's blocks `other` shares (the same object): a test of sharing.
  std::size_t SharedBlocks(const Snapshot& other) const;

  // For the engine (query/retrieve.cc).
  const std::vector<std::shared_ptr<const Block>>& blocks() const { return blocks_; }
  const std::vector<BlockRef>& refs() const { return refs_; }  // refs()[b] describes blocks()[b]
  // Bounding boxes in groups of kBoxGroup blocks (BoxAt gives the layout, BoxLo and BoxHi the
  // values): per feature lo, hi, and 1 where some slot lacks the feature; whole groups, so that
  // bounds vectorize over blocks.
  const std::vector<std::uint16_t>& boxes() const { return boxes_; }
  // The boxes of groups of kBoxGroup consecutive blocks (group g: blocks 16g..16g+15), in the
  // same layout by group: the union of their blocks' boxes, so that a query bounds 16 blocks
  // with one box first. Padding groups hold no value (lo 65535 > hi 0).
  const std::vector<std::uint16_t>& group_boxes() const { return group_boxes_; }
  std::size_t group_count() const { return (blocks_.size() + kBoxGroup - 1) / kBoxGroup; }
  const ConfigInfo& config(std::uint32_t id) const { return configs_[id]; }
  // The blocks holding the evaluations of configuration `id` (each once, in no order).
  const BlockList& config_blocks(std::uint32_t id) const {
    return config_blocks_[id];
  }
  // An upper bound of Sim^Task_e over every evaluation configuration `id` has had since the
  // snapshot was built, from the box of their normalized means (kept wide on updates: a mean
  // that moves widens it, a removal leaves it); -infinity for a configuration without
  // evaluations. Since Sim = Sim^State * Sim^Task with both in [0, 1], it bounds the
  // configuration's Sim as well.
  double TaskUpperBound(std::uint32_t id, const PreparedQuery& query) const;
  // Bit min(setup, 63) of every setup configuration `id` has had an evaluation in (kept like
  // the task box: updates only add bits).
  std::uint64_t ConfigSetupBits(std::uint32_t id) const { return config_setup_bits_[id]; }
  const std::vector<std::string>& setups() const { return *setups_; }
  // Normalized bin centers: normalized()[f][bin] = Normalize(BinCenter(bin)), in double.
  const std::vector<std::vector<double>>& normalized() const { return *normalized_; }

 private:
  Snapshot() = default;
  class Updater;  // query/snapshot_update.cc

  std::shared_ptr<const Schema> schema_;
  std::shared_ptr<const std::vector<std::vector<double>>> normalized_;
  std::shared_ptr<const std::vector<std::vector<float>>> normalized_f_;
  std::shared_ptr<const BehaviorIndex> behaviors_;
  std::shared_ptr<const std::unordered_map<std::string, std::uint32_t>> config_ids_;
  std::shared_ptr<const std::vector<std::string>> setups_;
  ChunkedVector<ConfigInfo, 256> configs_;
  ChunkedVector<BlockList, 64> config_blocks_;  // blocks of each configuration
  // Per configuration, 3 * performance features floats: the lo, hi (outward-rounded normalized
  // means; lo > hi where none is present) and 1 where some evaluation lacks the feature.
  ChunkedVector<float, 1024> task_boxes_;
  ChunkedVector<std::uint64_t, 512> config_setup_bits_;
  std::vector<std::shared_ptr<const Block>> blocks_;
  std::vector<BlockRef> refs_;
  std::vector<std::uint16_t> boxes_;
  std::vector<std::uint16_t> group_boxes_;
  std::size_t evaluation_count_ = 0;
};

}  // namespace bblib::query
