#include "query/snapshot_holder.h"

#include <utility>

#include "core/check.h"

namespace bblib::query {

SnapshotHolder::SnapshotHolder(std::shared_ptr<const Snapshot> initial)
    : current_(std::move(initial)) {
  BBLIB_CHECK(current_ != nullptr);
}

std::shared_ptr<const Snapshot> SnapshotHolder::Get() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

void SnapshotHolder::Set(std::shared_ptr<const Snapshot> snapshot) {
  BBLIB_CHECK(snapshot != nullptr);
  std::shared_ptr<const Snapshot> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    old = std::exchange(current_, std::move(snapshot));
  }
  // `old` is released here, outside the lock (it may free blocks).
}

Status SnapshotHolder::Update(const std::vector<EvaluationRecord>& evaluations,
                              const std::vector<ConfigurationSpec>& configurations,
                              const std::vector<Behavior>& behaviors) {
  std::lock_guard<std::mutex> writer(writer_mutex_);
  auto next = Get()->Apply(evaluations, configurations, behaviors);
  if (!next.ok()) return next.status();
  Set(std::move(next).value());
  return Status::Ok();
}

}  // namespace bblib::query
