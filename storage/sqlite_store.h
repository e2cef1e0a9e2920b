// The SQLite implementation of Store (store.h), over one connection. Opening checks the file
// (header, application_id, quick_check for read-only opens), takes the writer lock when asked,
// runs the migrations and creates the library's UUID. Writes run in BEGIN IMMEDIATE
// transactions, or in savepoints inside WriteBatch; reads in one snapshot each.
//
// Caches: case base schemas, configuration names, context keys and the evaluation rows the
// store last wrote are cached per store and dropped when a transaction rolls back or another
// connection committed (PRAGMA data_version). Inside WriteBatch the touched evaluations' rows
// are written once per batch, before its COMMIT (pending_evaluations.h).
// Thread-compatible: one thread at a time, as store.h says. Failures are Status values.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/contribution_writer.h"
#include "storage/pending_evaluations.h"
#include "storage/sqlite_connection.h"
#include "storage/store.h"
#include "storage/wal_checkpointer.h"
#include "storage/writer_lock.h"

namespace bblib {

class SqliteStore final : public Store {
 public:
  static Result<std::unique_ptr<Store>> Open(const std::string& path, const OpenOptions& options);
  ~SqliteStore() override;  // stops the background checkpointer before the connection closes

  // The background checkpointer (OpenOptions::background_checkpoint), or null; for tests.
  const WalCheckpointer* checkpointer() const { return checkpointer_.get(); }

  const std::string& uuid() const override { return uuid_; }
  int schema_version() const override { return schema_version_; }
  const std::string& location() const override { return path_; }

  Result<std::vector<Schema>> ListCaseBases() override;
  Result<Schema> GetCaseBase(const std::string& casebase) override;
  Status CreateCaseBase(const Schema& schema) override;
  Status AddStateFeature(const std::string& casebase, const StateFeature& feature) override;
  Status AddPerformanceFeature(const std::string& casebase,
                               const PerformanceFeature& feature) override;

  Result<PutReport> PutBehavior(const std::string& casebase, const Behavior& behavior,
                                NamePolicy policy) override;
  Result<Behavior> GetBehavior(const std::string& casebase, const std::string& name) override;
  Result<std::vector<Behavior>> ListBehaviors(const std::string& casebase) override;
  Result<PutReport> PutConfiguration(const std::string& casebase,
                                     const ConfigurationSpec& configuration,
                                     NamePolicy policy) override;
  Result<ConfigurationSpec> GetConfiguration(const std::string& casebase,
                                             const std::string& name) override;
  Result<std::vector<ConfigurationSpec>> ListConfigurations(const std::string& casebase) override;

  Result<RecordReport> RecordExperiences(const std::string& casebase,
                                         const std::vector<Experience>& experiences) override;
  Result<ApplyReport> Apply(const LibraryContent& content) override;
  Result<LibraryContent> Read(const std::string& casebase) override;
  Result<ForgetReport> Forget(const std::string& casebase, const std::string& source) override;
  Result<std::vector<EvaluationRecord>> ListEvaluations(const std::string& casebase,
                                                        const EvaluationFilter& filter) override;
  Result<Counts> Count(const std::string& casebase) override;
  Result<std::vector<Status>> WriteBatch(
      const std::vector<std::function<Status(Store&)>>& ops) override;
  Result<std::vector<Status>> WriteBatchFrom(const BatchSource& next) override;
  Status Backup(const std::string& out_path) override;
  // PRAGMA wal_checkpoint(RESTART): moves the WAL into the main file, and the next commit
  // writes over the same file from its start (cheaper than appending; journal_size_limit keeps
  // it bounded). Busy readers make it partial, which is not an error; inside a transaction it
  // is refused.
  Status Checkpoint() override;
  // PRAGMA synchronous of the connection: "off", "normal", "full" or "extra".
  Result<std::string> SynchronousMode() override;

 private:
  SqliteStore() = default;
  Status Initialize(const std::string& path, const OpenOptions& options);
  Status CreateMeta();

  // Drops the caches when a rollback or another connection's commit made them stale.
  Status RefreshCaches();
  // The case base (cached), or kNotFound naming it.
  Result<const CaseBaseInfo*> CaseBase(const std::string& name);
  // A configuration by any of its names (cached; valid until the caches are dropped), or null.
  Result<const ConfigRef*> Configuration(const CaseBaseInfo& casebase, const std::string& name);
  Status RequireWritable() const;
  Status AddFeature(const std::string& casebase, const StateFeature* state,
                    const PerformanceFeature* performance);
  Result<ApplyReport> ApplyCaseBase(const CaseBaseContent& content, ApplyReport report);
  Result<std::vector<EvaluationRecord>> ReadEvaluations(const CaseBaseInfo& casebase);
  Result<CaseBaseContent> ReadCaseBase(const CaseBaseInfo& casebase);
  // Writes the batch's pending evaluations into their rows (and the evaluation cache); called
  // before the batch commits and, outside any scope of their own, by the methods that read or
  // rewrite evaluation rows. Undone with the enclosing operation if it rolls back.
  Status FlushPendingEvaluations();

  std::unique_ptr<WriterLock> lock_;
  std::unique_ptr<Connection> connection_;
  // With OpenOptions::background_checkpoint; destroyed before connection_ (declared after it),
  // once ~SqliteStore has removed the WAL hook that calls it.
  std::unique_ptr<WalCheckpointer> checkpointer_;
  std::string path_;
  std::string uuid_;
  int schema_version_ = 0;
  bool read_only_ = false;

  std::int64_t seen_rollbacks_ = 0;
  std::int64_t seen_data_version_ = -1;
  // Inside WriteBatch's transaction no other connection can commit (BEGIN IMMEDIATE holds the
  // write lock), so RefreshCaches reads PRAGMA data_version once per batch, and the next
  // contribution id carries over from one RecordExperiences to the next (0: read it; dropped
  // with the caches, by Apply and when the batch ends).
  bool in_batch_ = false;
  bool batch_version_checked_ = false;
  std::int64_t next_contribution_id_ = 0;
  std::map<std::string, CaseBaseInfo> casebases_;
  std::map<std::int64_t, std::map<std::string, ConfigRef, std::less<>>> configurations_;
  std::map<std::int64_t, ContextCache> contexts_;  // per case base
  std::map<std::int64_t, EvaluationCache> evaluations_;  // per case base
  // Inside a batch: the evaluations its operations changed, written once before the COMMIT
  // (pending_evaluations.h). Survives the rollback of a failed operation (which undoes only
  // its own changes here), unlike the caches above.
  PendingEvaluations pending_;
};

// Milliseconds since the epoch (the commit time of experiences).
std::int64_t NowMs();

}  // namespace bblib
