// Adds contributions (experiences and imported aggregates) to one case base of a PostgreSQL
// library within the caller's write transaction, as storage/contribution_writer.h does for
// SQLite: appends them to their tables and pools them into their evaluations, each touched
// evaluation read once and written once (Finish: three statements for all of them, an upsert
// of their feature rows). Experiences are held and written together (four statements: ids
// reserved from the shared contribution_ids sequence in call order, the rows, their state and
// performance values) before an aggregate is added and in Finish, so ids follow call order,
// which is the fold order.
//
// Ownership: borrows the transaction, the case base and the context cache, which must outlive
// the writer. Thread-compatible. Database failures are pqxx exceptions (PgStore converts them);
// a failing call leaves the transaction to be rolled back by the caller.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/evaluation.h"
#include "core/experience.h"
#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/contribution_writer.h"
#include "storage/evaluation_table.h"
#include "storage/postgres/pg_values.h"

namespace bblib::pg {

class ContributionWriter {
 public:
  ContributionWriter(Tx& tx, const CaseBaseInfo* casebase, ContextCache* context_cache)
      : tx_(tx), casebase_(casebase), context_cache_(context_cache) {}

  // Reads the stored digests of these (origin, experience_id) keys in one query; afterwards
  // AddExperience looks keys up there instead of asking the database one by one, so every
  // key it is given must be among them.
  void Prefetch(const std::vector<std::pair<std::string, std::string>>& keys);

  // The duplicate check of AddExperience alone: false for a known key with the same digest,
  // kConflict for another digest, true for a new key, which it notes as known (so the same key
  // later in the call is a duplicate).
  Result<bool> CheckExperience(const std::string& origin, const std::string& experience_id,
                               const std::string& digest, std::size_t index);
  // An evaluation a call is about to touch.
  struct Key {
    ConfigRef configuration;
    Context context;
    std::string setup;
  };
  // Finds or creates the contexts and evaluations of `keys` in a few statements (instead of a
  // few per evaluation); they count as touched in this order.
  void Preload(const std::vector<Key>& keys);
  // Stores an experience that CheckExperience found new.
  void AppendExperience(const Experience& experience, const std::string& origin,
                        std::int64_t committed_at_ms, const ConfigRef& configuration,
                        const std::string& digest);

  // Stores a validated experience under (origin, experience_id) with its commit time. Returns
  // false for a duplicate (same key, same digest); kConflict naming the id and `index` for a
  // known key with another digest.
  Result<bool> AddExperience(const Experience& experience, const std::string& origin,
                             std::int64_t committed_at_ms, const ConfigRef& configuration,
                             const std::string& digest, std::size_t index);
  // Stores a validated aggregate (commit time set); false for a duplicate digest, kConflict for
  // a known digest with other content.
  Result<bool> AddAggregate(const Aggregate& aggregate, const ConfigRef& configuration,
                            std::size_t index);

  // Writes every touched evaluation and returns them, in the order first touched.
  std::vector<EvaluationRecord> Finish();

  std::int64_t contexts_added() const { return contexts_added_; }
  std::int64_t evaluations_added() const { return evaluations_added_; }

 private:
  struct Touched {
    std::int64_t id = 0;
    ConfigRef configuration;
    Context context;
    std::string setup;
    EvaluationStats stats;
  };
  // A held experience row and its values.
  struct Pending {
    std::string origin, experience_id, digest, setup, source, outcome;
    std::int64_t configuration_id = 0, committed_at_ms = 0, evaluation_id = 0;
    std::vector<std::int64_t> state_ids, performance_ids;
    std::vector<double> state_values, means, stds;
  };
  void FlushExperiences();
  std::int64_t ContextId(const Context& context);
  Touched* Evaluation(const ConfigRef& configuration, const Context& context,
                      std::int64_t context_id, const std::string& setup);

  Tx& tx_;
  const CaseBaseInfo* casebase_;
  ContextCache* context_cache_;
  std::vector<Pending> pending_;
  bool prefetched_ = false;
  std::map<std::pair<std::string, std::string>, std::string> known_;  // key -> digest
  std::map<EvaluationKey, std::size_t> index_;
  std::vector<Touched> touched_;
  std::int64_t contexts_added_ = 0;
  std::int64_t evaluations_added_ = 0;
};

}  // namespace bblib::pg
