// Snapshot::Updater: prepares the next snapshot from a base one (the body of Snapshot::Apply).
// It copies the base's pointers, works on private copies of the blocks and chunks it touches
// and publishes the result with Finish(). Used by one thread; internal to query/.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "query/snapshot.h"

namespace bblib::query {

class Snapshot::Updater {
 public:
  explicit Updater(const Snapshot& base);

  Status AddBehaviors(const std::vector<Behavior>& behaviors);
  Status AddConfigurations(const std::vector<ConfigurationSpec>& configurations);
  Status AddEvaluations(const std::vector<EvaluationRecord>& evaluations);
  std::shared_ptr<const Snapshot> Finish();

 private:
  Result<Slot> MakeSlot(const EvaluationRecord& record, std::uint32_t config,
                        const std::string& field);
  // Applies `slot` to the block of its configuration that holds its key or its twins (the same
  // configuration and context): replaced, inserted beside its twins, or (n == 0) removed.
  // False when no block of the configuration has either (the slot is then new to the blocks).
  bool UpsertIntoBlocks(Slot& slot);
  // Widens the task box of the slot's configuration (Snapshot::task_boxes_) to its means.
  void WidenTaskBox(const Slot& slot);
  // Makes block `index` (an existing one, or blocks().size() for a new one) from `slots` (in
  // slot order) and updates config_blocks_ for the configurations that joined or left it.
  void Publish(std::uint32_t index, std::vector<Slot> slots);
  // Sorts `slots` into the snapshot's slot order (SlotOrder in snapshot_updater.cc).
  void SortSlots(std::vector<Slot>& slots) const;
  std::uint64_t MortonKey(const std::vector<int>& bins) const;
  // Packs the fresh blocks' hot arrays into one allocation, in block order (a scan then reads
  // memory sequentially), and publishes them.
  void PackFresh();

  std::shared_ptr<Snapshot> next_;
  std::map<std::uint32_t, std::vector<Slot>> touched_;  // block -> working copy of its slots
  std::vector<Slot> pending_;  // new to the blocks, in arrival order (the last of a key wins)
  std::shared_ptr<std::vector<std::string>> setups_copy_;  // this update's setup table
  std::vector<std::pair<std::uint32_t, std::shared_ptr<Block>>> fresh_;  // blocks made here
};

}  // namespace bblib::query
