// SnapshotRegistry: the current query snapshot of every case base. Queries read the published
// snapshot without waiting for the writer; the writer thread builds the next one after each
// commit (from the committed delta: touched evaluations, new configurations and behaviors) and
// publishes it before the write is acknowledged. Thread-safe: Query from any thread; Build and
// Apply from the writer thread (or before serving starts).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/evaluation.h"
#include "core/query_request.h"
#include "core/schema.h"
#include "core/status.h"
#include "storage/store.h"

namespace bblib {

namespace query {
class Snapshot;
}

// What one committed batch changed in a case base.
struct SnapshotDelta {
  std::vector<EvaluationRecord> evaluations;
  std::vector<ConfigurationSpec> configurations;
  std::vector<Behavior> behaviors;
  bool rebuild = false;  // changes a delta cannot express (schema growth, removals, imports)
};
using SnapshotDeltas = std::map<std::string, SnapshotDelta>;

class SnapshotRegistry {
 public:
  SnapshotRegistry();
  ~SnapshotRegistry();

  // The snapshots a Build or Apply replaced. With a list, the caller takes them (the writer
  // releases them after the batch is answered: freeing a snapshot took ~4 us per operation on
  // the writer between commit and answer); without one they are released at once.
  using Replaced = std::vector<std::shared_ptr<const query::Snapshot>>;

  // (Re)builds a case base's snapshot from the store.
  Status Build(Store& store, const Schema& schema, Replaced* replaced = nullptr);
  // Applies committed deltas; a delta that fails to apply rebuilds from `store`.
  void Apply(Store& store, const SnapshotDeltas& deltas, Replaced* replaced = nullptr);

  Result<Answer> Query(const std::string& casebase, const QueryRequest& request) const;
  std::shared_ptr<const query::Snapshot> Get(const std::string& casebase) const;

 private:
  mutable std::shared_mutex mutex_;
  std::map<std::string, std::shared_ptr<const query::Snapshot>> snapshots_;
};

}  // namespace bblib
