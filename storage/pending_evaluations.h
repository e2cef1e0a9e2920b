// The evaluations a write batch (SqliteStore::WriteBatchFrom) has changed but not yet written:
// each operation's ContributionWriter leaves its touched evaluations here instead of writing
// their rows, and the batch writes each one once, before its COMMIT (Flush). Between
// operations the entries are the truth about those evaluations (their rows are older).
//
// Failure: every change is journaled, so an operation whose savepoint rolls back also undoes
// what it did here (RollbackTo a Mark taken before it); a write of the rows inside an
// operation (Flush, before a method that reads evaluation rows) is undone the same way.
//
// Ownership: owned by the store; copies the case base it needs to write rows. Thread-compatible.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "core/stats.h"
#include "storage/casebase_table.h"
#include "storage/evaluation_table.h"
#include "storage/sqlite_connection.h"

namespace bblib {

class PendingEvaluations {
 public:
  struct Entry {
    std::int64_t id = 0;     // the evaluation's row
    EvaluationStats stats;   // the evaluation now
    EvaluationStats stored;  // what its rows hold (the write is the difference)
  };

  bool empty() const { return size_ == 0; }
  // The entry of `key` in case base `casebase_id`, or null (valid until the next change).
  const Entry* Find(std::int64_t casebase_id, const EvaluationKey& key) const;
  // Sets the entry of `key`; `casebase` (copied) is the schema its rows are written with.
  void Put(const CaseBaseInfo& casebase, const EvaluationKey& key, Entry entry);

  // A point to roll back to, and rolling back to it (undoes every Put and Flush since).
  std::size_t Mark() const { return journal_.size(); }
  void RollbackTo(std::size_t mark);
  // Drops the journal: what is pending can no longer be undone piecewise (the outermost
  // operation of a batch succeeded; a failing batch discards everything with Clear).
  void Settle() { journal_.clear(); }

  // Writes every entry's rows (SaveEvaluation, only what differs), calls `written` for each
  // (case base id, key, entry) and removes them all, journaled. On failure the caller's
  // transaction must roll back (and RollbackTo restores the entries).
  Status Flush(Connection* connection,
               const std::function<void(std::int64_t, const EvaluationKey&, const Entry&)>&
                   written);
  // Forgets everything (the batch ended, committed or not).
  void Clear();

  // RAII: rolls back to the mark taken at construction unless Keep() was called.
  class Guard {
   public:
    explicit Guard(PendingEvaluations* pending) : pending_(pending), mark_(pending->Mark()) {}
    Guard(const Guard&) = delete;
    Guard& operator=(const Guard&) = delete;
    ~Guard() {
      if (pending_ != nullptr) pending_->RollbackTo(mark_);
    }
    void Keep() { pending_ = nullptr; }

   private:
    PendingEvaluations* pending_;
    std::size_t mark_;
  };

 private:
  struct Undo {
    std::int64_t casebase_id;
    EvaluationKey key;
    std::optional<Entry> before;  // nullopt: the key had no entry
  };

  // The schema each case base's rows are written with: the newest seen (features are only
  // appended, so it covers every entry), kept until Clear so a rollback can restore entries.
  std::map<std::int64_t, CaseBaseInfo> infos_;
  std::map<std::int64_t, std::map<EvaluationKey, Entry>> entries_;  // by case base id
  std::size_t size_ = 0;
  std::vector<Undo> journal_;
};

}  // namespace bblib
