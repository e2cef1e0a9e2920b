// The PostgreSQL implementation of Store (store.h), through libpqxx, over one connection that
// is opened lazily and reopened after it breaks. A library is the set of bblib tables in one
// schema (the connection's current schema: `public`, or the first of the search_path, which a
// URL can set with options=-csearch_path%3Dname).
//
// Transactions: every write runs in a READ COMMITTED transaction that, before its first write,
// updates the single row of table `writer` (changes = changes + 1). That row lock serializes
// writers across every process on the library, as SQLite's single writer does, so contribution
// ids (one sequence) follow commit order and Forget's recomputation folds in the order the
// incremental updates did; the counter tells followers that something was committed. A
// WriteBatch takes the row at its first write method (a batch whose ops only read takes no
// lock and counts nothing, so servers catching up do not wake each other). Reads run
// in REPEATABLE READ READ ONLY transactions (one snapshot, never blocked by writers). Inside
// WriteBatch the methods run in savepoints of the one batch transaction. Serialization failures
// and deadlocks (40001, 40P01) are retried with backoff, up to 10 attempts; a broken connection
// is reopened once per call.
//
// Failures: an unreachable server or a broken connection is kUnavailable naming the location
// (password removed), or once open OpenOptions::display_name with a fixed text instead of
// libpq's (a server's store: no host, socket or SQL reaches a client); a commit whose outcome
// is unknown is kUnavailable saying so (retrying is safe: experiences are idempotent by id).
// Other database errors are kInternal. Caches (case base schemas checked by revision,
// configuration names and contexts, which are never deleted) are dropped on every rollback.
// Thread-compatible: one thread at a time, as store.h says.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/contribution_writer.h"
#include "storage/postgres/pg_values.h"
#include "storage/store.h"

namespace bblib {

class PgStore final : public Store {
 public:
  // Opens the library at `url` (postgresql://...), creating its tables when `options.create`
  // and the schema holds none. options.hold_writer_lock and sync are ignored: several servers
  // may share one PostgreSQL library, and every commit is durable (synchronous_commit as the
  // server has it).
  static Result<std::unique_ptr<Store>> Open(const std::string& url, const OpenOptions& options);

  const std::string& uuid() const override { return uuid_; }
  int schema_version() const override { return schema_version_; }
  const std::string& location() const override { return location_; }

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
  // Writes the library, read in one snapshot, as a new SQLite library file at `out_path`
  // (through Apply; the copy carries this library's UUID, the experiences keep their origins
  // and commit times, and its evaluations are pooled in (origin, id) order, so their last bits
  // may differ from this library's when contributions were recorded in another order).
  Status Backup(const std::string& out_path) override;

  // The library is shared: other processes may write it (store.h, change tracking).
  bool shared() const override { return true; }
  // The number of write transactions committed to the library so far (table writer): a
  // follower polls it to learn that its snapshot is stale.
  Result<std::int64_t> ChangeCounter() override;
  // SHOW synchronous_commit of the session.
  Result<std::string> SynchronousMode() override;
  // Starts at the counter read when the store was opened; each own commit that counted n moves
  // it to n when it was n - 1 (no foreign commit in between).
  std::int64_t synced_changes() const override { return synced_; }
  void MarkSynced(std::int64_t changes) override { synced_ = changes; }

 private:
  // kBatch: a write transaction that takes the writer row at its first write (WriteBatch).
  enum class Mode { kRead, kWrite, kSetup, kBatch };
  PgStore() = default;
  Status Initialize(const std::string& url, const OpenOptions& options);

  // Runs `body` in a transaction of `mode` (a savepoint inside WriteBatch), converting
  // libpqxx exceptions into Status and retrying as the class comment says. `body` may run more
  // than once and must set its outputs afresh each time.
  Status Transact(Mode mode, const std::function<Status(pg::Tx&)>& body);
  Status RunTopLevel(Mode mode, const std::function<Status(pg::Tx&)>& body);
  void Connect();
  void DropCaches();
  // Updates the writer row in `tx` (the current scope of depth depth_) and notes the count.
  void TakeWriterRow(pg::Tx& tx);
  // Leaves scope depth_ of a batch, kept (released) or rolled back: a writer row taken inside
  // a rolled-back scope is no longer held.
  void LeaveScope(bool kept);

  // The case base (cached while its id and revision hold), or kNotFound naming it.
  Result<const CaseBaseInfo*> CaseBase(pg::Tx& tx, const std::string& name);
  // A configuration by any of its names (cached), or nullopt.
  std::optional<ConfigRef> Configuration(pg::Tx& tx, const CaseBaseInfo& casebase,
                                         const std::string& name);
  Status AddFeature(const std::string& casebase, const StateFeature* state,
                    const PerformanceFeature* performance);
  Status ApplyCaseBase(pg::Tx& tx, const CaseBaseContent& content, ApplyReport* report);
  Result<CaseBaseContent> ReadCaseBase(pg::Tx& tx, const CaseBaseInfo& casebase);
  std::vector<EvaluationRecord> ReadEvaluations(pg::Tx& tx, const CaseBaseInfo& casebase);

  std::string conninfo_;  // the URL with a connect timeout
  std::string location_;  // the URL without its password
  // What messages call the library: location_, or OpenOptions::display_name once open (then
  // without the engine's text: engine_text_ false).
  std::string display_;
  bool engine_text_ = true;
  std::string uuid_;
  int schema_version_ = 0;
  bool read_only_ = false;
  int lock_timeout_ms_ = 5000;
  std::unique_ptr<pqxx::connection> connection_;
  pg::Tx* batch_ = nullptr;  // the innermost open transaction of a WriteBatch
  // Set when a savepoint met a failure that dooms the whole batch transaction.
  std::optional<Status> batch_failure_;
  bool batch_retry_ = false;

  // Change tracking (store.h): the count up to which every commit is known to the owner, and
  // the writer row of the open transaction (taken, the count it gave, the scope that holds it;
  // scopes: 0 the transaction, 1 a batch op's savepoint, 2... nested savepoints).
  std::int64_t synced_ = 0;
  bool writer_taken_ = false;
  std::int64_t writer_changes_ = 0;
  int writer_depth_ = 0;
  int depth_ = 0;

  std::map<std::string, CaseBaseInfo> casebases_;
  std::map<std::int64_t, std::map<std::string, ConfigRef, std::less<>>> configurations_;
  std::map<std::int64_t, ContextCache> contexts_;  // per case base
};

}  // namespace bblib
