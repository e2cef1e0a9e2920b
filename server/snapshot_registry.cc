#include "server/snapshot_registry.h"

#include <cstdio>
#include <utility>

#include "query/retrieve.h"
#include "query/snapshot.h"

namespace bblib {

SnapshotRegistry::SnapshotRegistry() = default;
SnapshotRegistry::~SnapshotRegistry() = default;

Status SnapshotRegistry::Build(Store& store, const Schema& schema, Replaced* replaced) {
  BBLIB_ASSIGN_OR_RETURN(auto configurations, store.ListConfigurations(schema.name));
  BBLIB_ASSIGN_OR_RETURN(auto behaviors, store.ListBehaviors(schema.name));
  BBLIB_ASSIGN_OR_RETURN(auto evaluations, store.ListEvaluations(schema.name, {}));
  BBLIB_ASSIGN_OR_RETURN(auto snapshot,
                         query::Snapshot::Build(schema, configurations, behaviors, evaluations));
  std::shared_ptr<const query::Snapshot> old;
  {
    std::unique_lock lock(mutex_);
    old = std::exchange(snapshots_[schema.name], std::move(snapshot));
  }
  if (replaced != nullptr && old != nullptr) replaced->push_back(std::move(old));
  return Status::Ok();
}

void SnapshotRegistry::Apply(Store& store, const SnapshotDeltas& deltas, Replaced* replaced) {
  for (const auto& [casebase, delta] : deltas) {
    std::shared_ptr<const query::Snapshot> current = Get(casebase);
    if (current != nullptr) {
      auto next = current->Apply(delta.evaluations, delta.configurations, delta.behaviors);
      if (next.ok()) {
        {
          std::unique_lock lock(mutex_);
          snapshots_[casebase] = std::move(next).value();
        }
        // `current` holds the replaced snapshot (with queries that still read it).
        if (replaced != nullptr) replaced->push_back(std::move(current));
        continue;
      }
      std::fprintf(stderr, "bblib serve: snapshot update of %s failed (%s); rebuilding\n",
                   casebase.c_str(), next.status().ToString().c_str());
    }
    auto schema = store.GetCaseBase(casebase);
    Status built = schema.ok() ? Build(store, *schema, replaced) : schema.status();
    if (!built.ok()) {
      std::fprintf(stderr, "bblib serve: snapshot of %s could not be built: %s\n",
                   casebase.c_str(), built.ToString().c_str());
    }
  }
}

std::shared_ptr<const query::Snapshot> SnapshotRegistry::Get(const std::string& casebase) const {
  std::shared_lock lock(mutex_);
  auto it = snapshots_.find(casebase);
  return it == snapshots_.end() ? nullptr : it->second;
}

Result<Answer> SnapshotRegistry::Query(const std::string& casebase,
                                       const QueryRequest& request) const {
  std::shared_ptr<const query::Snapshot> snapshot = Get(casebase);
  if (snapshot == nullptr) return NotFound("no case base '" + casebase + "'");
  return query::Retrieve(*snapshot, request);
}

}  // namespace bblib
