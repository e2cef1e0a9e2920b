#include "storage/pending_evaluations.h"

#include <utility>

namespace bblib {

const PendingEvaluations::Entry* PendingEvaluations::Find(std::int64_t casebase_id,
                                                          const EvaluationKey& key) const {
  if (size_ == 0) return nullptr;
  auto casebase = entries_.find(casebase_id);
  if (casebase == entries_.end()) return nullptr;
  auto found = casebase->second.find(key);
  return found == casebase->second.end() ? nullptr : &found->second;
}

void PendingEvaluations::Put(const CaseBaseInfo& casebase, const EvaluationKey& key,
                             Entry entry) {
  auto info = infos_.find(casebase.id);
  if (info == infos_.end()) {
    infos_.emplace(casebase.id, casebase);
  } else if (info->second.revision != casebase.revision) {
    info->second = casebase;
  }
  auto& entries = entries_[casebase.id];
  auto found = entries.find(key);
  if (found == entries.end()) {
    journal_.push_back({casebase.id, key, std::nullopt});
    entries.emplace(key, std::move(entry));
    ++size_;
  } else {
    journal_.push_back({casebase.id, key, std::move(found->second)});
    found->second = std::move(entry);
  }
}

void PendingEvaluations::RollbackTo(std::size_t mark) {
  while (journal_.size() > mark) {
    Undo& undo = journal_.back();
    auto& entries = entries_[undo.casebase_id];
    auto found = entries.find(undo.key);
    if (undo.before) {
      if (found == entries.end()) {
        entries.emplace(undo.key, std::move(*undo.before));
        ++size_;
      } else {
        found->second = std::move(*undo.before);
      }
    } else if (found != entries.end()) {
      entries.erase(found);
      --size_;
    }
    journal_.pop_back();
  }
}

Status PendingEvaluations::Flush(
    Connection* connection,
    const std::function<void(std::int64_t, const EvaluationKey&, const Entry&)>& written) {
  for (auto& [casebase_id, entries] : entries_) {
    const CaseBaseInfo& info = infos_.at(casebase_id);
    for (auto& [key, entry] : entries) {
      BBLIB_RETURN_IF_ERROR(
          SaveEvaluation(connection, info, entry.id, entry.stats, &entry.stored));
      written(casebase_id, key, entry);
    }
  }
  // Removed, journaled: a rollback of the enclosing savepoint undoes the rows and restores the
  // entries as they were (with what the rows held before).
  for (auto& [casebase_id, entries] : entries_) {
    for (auto& [key, entry] : entries) journal_.push_back({casebase_id, key, std::move(entry)});
    entries.clear();
  }
  size_ = 0;
  return Status::Ok();
}

void PendingEvaluations::Clear() {
  infos_.clear();
  entries_.clear();
  size_ = 0;
  journal_.clear();
}

}  // namespace bblib
