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
  // Replaces, inserts or (n == 0) removes `slot` among `slots`, keeping each configuration's
  // slots adjacent and sorted by (bins, setup).
  void Upsert(std::vector<Slot>& slots, Slot slot);
  void Publish(std::uint32_t index, std::vector<Slot> slots);
  std::uint64_t MortonKey(const std::vector<Slot>& slots) const;
  // Packs the fresh blocks' hot arrays into one allocation, in block order (a scan then reads
  // memory sequentially), and publishes them.
  void PackFresh();

  std::shared_ptr<Snapshot> next_;
  std::map<std::uint32_t, std::vector<Slot>> touched_;  // block -> working copy of its slots
  std::map<std::uint32_t, std::vector<Slot>> pending_;  // configuration without block -> slots
  std::shared_ptr<std::vector<std::string>> setups_copy_;
  std::vector<std::pair<std::uint32_t, std::shared_ptr<Block>>> fresh_;  // blocks made here  // this update's setup table
};

}  // namespace bblib::query
