// Adds contributions (experiences and imported aggregates) to one case base within one open
// write transaction: appends them to their tables and pools them into their evaluations. Each
// touched evaluation is read once and written once (Finish), so a batch does per-evaluation,
// not per-experience, work for the statistics. Contribution ids come from one sequence shared by
// experiences and aggregates, which fixes the fold order of evaluation_table.h.
//
// Ownership: borrows the connection, the case base and the caches (context bins -> row id,
// evaluation key -> row), all of which must outlive the writer. Thread-compatible. A failing call leaves the
// transaction to be rolled back by the caller.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/evaluation.h"
#include "core/experience.h"
#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/evaluation_table.h"
#include "storage/pending_evaluations.h"
#include "storage/sqlite_connection.h"

namespace bblib {

// Context row ids of one case base by their bins (schema order, kMissing where absent).
using ContextCache = std::map<std::vector<int>, std::int64_t>;
// Evaluation rows of one case base as the writer last saved them (row id, stats), so a group
// commit's operations do not read back what the previous ones wrote. Like the context cache it
// is only valid while no transaction rolled back (the store drops it then).
using EvaluationCache = std::map<EvaluationKey, std::pair<std::int64_t, EvaluationStats>>;
// Entries of an EvaluationCache (each some hundred bytes).
inline constexpr std::size_t kMaxCachedEvaluations = 4096;

class ContributionWriter {
 public:
  // `evaluation_cache` may be null (every touched evaluation is then read from the table).
  // With `pending` (inside a write batch), evaluations are taken from it first and Finish
  // leaves them there instead of writing their rows (the batch writes them once, at its end).
  ContributionWriter(Connection* connection, const CaseBaseInfo* casebase,
                     ContextCache* context_cache, EvaluationCache* evaluation_cache = nullptr,
                     PendingEvaluations* pending = nullptr)
      : connection_(connection),
        casebase_(casebase),
        context_cache_(context_cache),
        evaluation_cache_(evaluation_cache),
        pending_(pending) {}

  // Reads the next contribution id; call once before adding. A caller that knows it (the
  // next_id() of the previous writer in the same write transaction, with nothing else added
  // since) passes it and saves the query; 0 reads it.
  Status Start(std::int64_t known_next_id = 0);
  // The id the next contribution would get (after Start).
  std::int64_t next_id() const { return next_id_; }

  // Stores a validated experience under (origin, experience_id) with its commit time (the
  // experience's own origin and committed_at_ms are not read). Returns false for a duplicate
  // (same key, same digest); kConflict naming the id and `index` for a known key with another
  // digest.
  Result<bool> AddExperience(const Experience& experience, const std::string& origin,
                             std::int64_t committed_at_ms, const ConfigRef& configuration,
                             const std::string& digest, std::size_t index);
  // Stores a validated aggregate (commit time set); false for a duplicate digest, kConflict for
  // a known digest with other content.
  Result<bool> AddAggregate(const Aggregate& aggregate, const ConfigRef& configuration,
                            std::size_t index);

  // Writes every touched evaluation (and into the evaluation cache), or with `pending` puts
  // them there, and returns them, in the order first touched.
  Result<std::vector<EvaluationRecord>> Finish();

  std::int64_t contexts_added() const { return contexts_added_; }
  std::int64_t evaluations_added() const { return evaluations_added_; }

 private:
  struct Touched {
    EvaluationKey key;
    std::int64_t id = 0;
    ConfigRef configuration;
    Context context;
    std::string setup;
    EvaluationStats stats;
    EvaluationStats stored;  // what its rows hold (Finish writes only the difference)
  };
  Result<std::int64_t> ContextId(const Context& context);
  Result<Touched*> Evaluation(const ConfigRef& configuration, const Context& context,
                              std::int64_t context_id, const std::string& setup);

  Connection* connection_;
  const CaseBaseInfo* casebase_;
  ContextCache* context_cache_;
  EvaluationCache* evaluation_cache_;
  PendingEvaluations* pending_;
  std::int64_t next_id_ = 0;
  // Hot statements of AddExperience, fetched once per batch.
  sqlite3_stmt* find_experience_ = nullptr;
  sqlite3_stmt* insert_experience_ = nullptr;
  std::string state_blob_, performance_blob_;  // the row's value BLOBs, reused per experience
  std::map<EvaluationKey, std::size_t> index_;
  std::vector<Touched> touched_;
  std::int64_t contexts_added_ = 0;
  std::int64_t evaluations_added_ = 0;
};

// The content digest of an aggregate (everything but its key and commit time).
std::string AggregateContentDigest(const Schema& schema, const Aggregate& aggregate,
                                   const std::string& configuration_hash);

}  // namespace bblib
