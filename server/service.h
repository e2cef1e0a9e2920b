// Service: bblib's use cases behind the HTTP adapter, with no HTTP or JSON types. It owns the
// one writer (WriteQueue over a write Store holding the library's lock), a pool of read-only
// connections for reads, a schema cache, and the query snapshots (updated on the writer thread
// after every committed write, before the write is acknowledged).
//
// Thread-safe: every method may be called from any request thread. Errors are Status values
// with the codes the HTTP adapter maps (core/status.h).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "core/library.h"
#include "core/query_request.h"
#include "server/read_pool.h"
#include "server/write_queue.h"
#include "storage/store.h"

namespace bblib {

namespace query {
class Snapshot;
}
class Metrics;
class SnapshotRegistry;
class StoreFollower;
struct SnapshotDelta;
using SnapshotDeltas = std::map<std::string, SnapshotDelta>;

struct ServiceOptions {
  std::string db = "./bblib.db";
  SyncMode sync = SyncMode::kFull;
  bool read_only = false;           // refuse every write with kFailedPrecondition
  std::size_t read_connections = 4;
  WriteQueueOptions queue;
  // Shared libraries (PostgreSQL): how often to look for other servers' commits, which the
  // query snapshots then catch up with (server/store_follower.h). 0: never.
  std::chrono::milliseconds follow_interval{250};
};

// An experience as posted: the experience plus an optional inline configuration.
struct ExperienceWrite {
  Experience experience;
  bool has_inline = false;
  ConfigurationSpec configuration;   // when has_inline
  std::vector<Behavior> definitions;  // when has_inline
};

struct Health {
  std::string uuid;
  int schema_version = 0;
  std::vector<std::pair<std::string, Counts>> casebases;
};

class Service {
 public:
  // Opens (creating with the reference case base when new) the library and builds the query
  // snapshots. `metrics` may be null; it must outlive the service.
  static Result<std::unique_ptr<Service>> Open(const ServiceOptions& options, Metrics* metrics);
  ~Service();

  // Drains and commits queued writes, checkpoints the WAL, releases the library. Idempotent.
  void Stop();

  // The counts come from a cache that is exact after every commit (see health_ below): no row
  // is counted unless the library changed since the last count. A shared library (PostgreSQL)
  // costs one read of its change counter per call, which fails with kUnavailable while the
  // database is down.
  Result<Health> GetHealth();
  // How the write connection makes a commit durable, as the engine reported it when the
  // library was opened (Store::SynchronousMode): what --sync actually set, for /metrics.
  const std::string& synchronous_mode() const { return synchronous_mode_; }
  Result<std::vector<Schema>> ListCaseBases();
  Result<Schema> GetCaseBase(const std::string& casebase);  // a copy from the cache; kNotFound
  // The cached schema itself, shared and immutable (no copy: what every request uses);
  // kNotFound. A schema change replaces the cached pointer; holders keep the old one.
  Result<std::shared_ptr<const Schema>> SchemaOf(const std::string& casebase);
  Result<Counts> Count(const std::string& casebase);
  Status CreateCaseBase(const Schema& schema);
  Status AddStateFeature(const std::string& casebase, const StateFeature& feature);
  Status AddPerformanceFeature(const std::string& casebase, const PerformanceFeature& feature);

  Result<PutReport> PutBehavior(const std::string& casebase, const Behavior& behavior);
  Result<Behavior> GetBehavior(const std::string& casebase, const std::string& name);
  Result<std::vector<Behavior>> ListBehaviors(const std::string& casebase);
  Result<PutReport> PutConfiguration(const std::string& casebase, const ConfigurationSpec& spec);
  Result<ConfigurationSpec> GetConfiguration(const std::string& casebase, const std::string& name);
  Result<std::vector<ConfigurationSpec>> ListConfigurations(const std::string& casebase);

  // All or nothing: inline configurations (and their definitions) are stored with the batch.
  Result<RecordReport> RecordExperiences(const std::string& casebase,
                                         std::vector<ExperienceWrite> writes);
  // The same without waiting for the commit: `done` gets the report (or the failure) on the
  // writer's answer thread once the batch holding it is committed and visible to queries
  // (WriteQueue::SubmitAsync). Ok when queued; otherwise the refusal, and `done` never runs.
  using RecordDone = std::function<void(Result<RecordReport>)>;
  Status RecordExperiencesAsync(const std::string& casebase, std::vector<ExperienceWrite> writes,
                                RecordDone done);
  Result<std::vector<EvaluationRecord>> ListEvaluations(const std::string& casebase,
                                                        const EvaluationFilter& filter);
  Result<ForgetReport> Forget(const std::string& casebase, const std::string& source);
  Result<ApplyReport> Import(const LibraryContent& content);
  Result<LibraryContent> Export(const std::string& casebase);

  Result<Answer> Query(const std::string& casebase, const QueryRequest& request);

  const std::string& uuid() const { return uuid_; }
  int schema_version() const { return schema_version_; }

  // The writer thread's CPU time, operations committed, and its estimate of a commit's fixed
  // cost (WriteQueue; for benchmarks and metrics).
  std::chrono::nanoseconds WriterCpu() const { return writer_->writer_cpu(); }
  std::uint64_t WriterOperations() const { return writer_->operations(); }
  std::chrono::nanoseconds WriterFixedCost() const { return writer_->fixed_cost(); }

 private:
  Service() = default;
  Status CheckWritable() const;
  Status RefreshSchemas(Store& store);
  std::vector<std::shared_ptr<const Schema>> Schemas() const;  // a copy of schemas_
  // Runs `op` on the writer; `delta` collects what to apply to the snapshots after the commit
  // (kept only when the op succeeds).
  Status Write(const std::function<Status(Store&, SnapshotDeltas*)>& op);
  // Runs `op` (and keeps its deltas) on the writer thread, inside a batch.
  Status RunWrite(const std::function<Status(Store&, SnapshotDeltas*)>& op, Store& store);
  void OnCommit(Store& store, bool committed, std::size_t batch_size,
                std::chrono::nanoseconds commit_time);
  // Writer thread, after a batch was answered: frees what OnCommit replaced.
  void OnAnswered();
  // Follower: has the writer catch up with `changes` (other servers' commits).
  Status CatchUp(std::int64_t changes);
  // Writer thread: rebuilds every snapshot and the schema cache after reading the counter.
  void RebuildAll(Store& store);
  // Copies health_'s counts into `out` when they were taken at (commits, changes).
  bool CachedHealth(std::uint64_t commits, std::int64_t changes, Health* out);

  ServiceOptions options_;
  Metrics* metrics_ = nullptr;
  std::string uuid_;
  std::string synchronous_mode_;  // Store::SynchronousMode() at open
  int schema_version_ = 0;
  std::unique_ptr<ReadPool> readers_;
  std::unique_ptr<WriteQueue> writer_;
  std::unique_ptr<SnapshotRegistry> snapshots_;

  mutable std::shared_mutex schemas_mutex_;
  std::vector<std::shared_ptr<const Schema>> schemas_;  // every case base, in name order

  // Writer-thread only: what the successful ops of the batch being committed changed.
  std::unique_ptr<SnapshotDeltas> batch_deltas_;
  // Writer-thread only: the snapshots the last batches replaced and the deltas they applied,
  // freed by OnAnswered after their submitters were woken (not between commit and answers).
  std::vector<std::shared_ptr<const query::Snapshot>> replaced_;
  std::unique_ptr<std::vector<SnapshotDeltas>> applied_;
  std::int64_t catch_up_to_ = 0;  // writer thread: a count the snapshots must reach
  std::unique_ptr<StoreFollower> follower_;  // shared libraries only
  bool shared_ = false;                      // the store's shared(): other servers may write

  // GET /v1/health's counts and the state of the library they were taken at: this server's
  // commit count (commits_, moved by OnCommit after its commit and schema refresh, before the
  // write is acknowledged) and, for a shared library, the database's change counter (other
  // servers' commits). Counts read after both values include every commit those count, so a
  // cached entry with the current pair is exact; any other pair recounts (docs/server.md).
  struct HealthCounts {
    bool valid = false;
    std::uint64_t commits = 0;
    std::int64_t changes = 0;
    std::vector<std::pair<std::string, Counts>> casebases;
  };
  std::atomic<std::uint64_t> commits_{0};
  std::mutex health_mutex_;        // guards health_
  std::mutex health_count_mutex_;  // one recount at a time; the others then use its result
  HealthCounts health_;
};

}  // namespace bblib
