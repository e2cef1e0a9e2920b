// SnapshotHolder: the current snapshot of a case base, swapped atomically after each committed
// write. Readers take a shared_ptr (Get) and query it as long as they like; a writer prepares
// the next snapshot from the current one without blocking readers and publishes it in one
// pointer swap, so a reader sees either the old or the new snapshot, never a mix.
//
//   SnapshotHolder holder(*Snapshot::Build(...));
//   auto answer = Retrieve(*holder.Get(), request);          // any thread
//   Status s = holder.Update(report.evaluations, {}, {});    // writer threads (serialized)
//
// Thread-safety: all methods may be called from any thread. Ownership: the holder shares the
// snapshot with its readers. Failure: Update returns Apply's error and keeps the current one.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "query/snapshot.h"

namespace bblib::query {

class SnapshotHolder {
 public:
  explicit SnapshotHolder(std::shared_ptr<const Snapshot> initial);

  std::shared_ptr<const Snapshot> Get() const;
  void Set(std::shared_ptr<const Snapshot> snapshot);
  // Applies the batch to the current snapshot and publishes the result (writers serialized).
  Status Update(const std::vector<EvaluationRecord>& evaluations,
                const std::vector<ConfigurationSpec>& configurations = {},
                const std::vector<Behavior>& behaviors = {});

 private:
  mutable std::mutex mutex_;  // guards current_ (held only for the pointer copy)
  std::mutex writer_mutex_;   // serializes Update
  std::shared_ptr<const Snapshot> current_;
};

}  // namespace bblib::query
