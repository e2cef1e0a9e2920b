// The library's store: one interface that SQL engines implement (SQLite now, PostgreSQL later).
// Everything above the store (CLI, server, query snapshot builder) uses only this header.
//
// Thread-safety: a Store object is used by one thread at a time (the server's writer thread
// owns one; readers open their own read-only stores). Every write method is atomic: it commits
// fully or changes nothing, and returns a Status naming the problem. Inside WriteBatch the write
// methods run in savepoints of the one batch transaction instead.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/context.h"
#include "core/counts.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/library.h"
#include "core/schema.h"
#include "core/stats.h"
#include "core/status.h"

namespace bblib {

enum class SyncMode { kFull, kNormal };

struct OpenOptions {
  bool read_only = false;   // open an existing file read-only (merge inputs, readers)
  bool create = true;       // create the file (and run migrations) when it does not exist
  SyncMode sync = SyncMode::kFull;
  int busy_timeout_ms = 5000;
  // Hold the library's writer lock for the store's lifetime (the server, CLI writes). A second
  // holder is refused with kFailedPrecondition naming the file and the holder's pid.
  bool hold_writer_lock = false;
  // SQLite: checkpoint the WAL on a thread of the store's own (storage/wal_checkpointer.h)
  // instead of inside the commit that passes the bound, so commits never wait for a large
  // checkpoint (the server). Ignored for read-only opens, in-memory databases and PostgreSQL.
  bool background_checkpoint = false;
  // SQLite: the WAL's bound in frames (pages): a checkpoint runs once a commit takes the WAL
  // past it, and a WAL a reader let grow is cut back to it (journal_size_limit). 16 384 frames
  // are 33 MiB at 2 KiB pages (docs/storage_format.md); tests use small bounds.
  int wal_bound_frames = kDefaultWalBoundFrames;
  static constexpr int kDefaultWalBoundFrames = 16384;
  // PRAGMA page_size of a library file this open creates (bytes: a power of two, 512 to
  // 65 536); an existing file keeps the page size it was made with. Smaller pages than
  // SQLite's 4 KiB mean fewer WAL bytes per commit: a group commit dirties about 2.7 pages per
  // experience, each a leaf of an index or of the evaluations touched (docs/storage_format.md).
  int page_size = kNewLibraryPageSize;
  static constexpr int kNewLibraryPageSize = 2048;
  // What the store's messages call the library once it is open. Empty (the CLI): its file
  // path, or its PostgreSQL URL without the password, with the engine's own error text. Set
  // (the server: "the library"), failures after the open name only this and carry fixed texts
  // instead of the engine's (no path, host, SQL or exception text), since they may reach an
  // HTTP client; a failing open still names the location with the engine's text (it reaches
  // the one who opens: the server's stderr at startup). Internal failures (HTTP 500, never
  // shown to a client) keep the engine's text. docs/answer_text.md.
  std::string display_name;
  static constexpr const char* kServerDisplayName = "the library";  // what bblib serve sets
};

// What to do with a known name whose content differs.
enum class NamePolicy {
  kConflict,  // refuse with kConflict (HTTP)
  kRename,    // store the incoming one as `name~<hash8>` (import and merge, SPEC section 2)
};

struct PutReport {
  std::string name;  // the name it is stored under (renamed when the policy renamed it)
  std::string hash;  // content address
  bool created = false;  // the content was new to the library
  bool renamed = false;
};

struct RecordReport {
  std::int64_t stored = 0;
  std::int64_t duplicates = 0;
  std::vector<EvaluationRecord> evaluations;  // each touched evaluation once, after the write
};

struct ApplyReport {
  std::int64_t behaviors_added = 0;
  std::int64_t configurations_added = 0;
  std::int64_t contexts_added = 0;
  std::int64_t evaluations_added = 0;
  std::int64_t experiences_added = 0;
  std::int64_t aggregates_added = 0;
  std::int64_t duplicates = 0;             // contributions the library already had
  std::vector<std::string> renames;        // "casebase: behavior a -> a~1234abcd"
  std::vector<EvaluationRecord> evaluations;  // each touched evaluation once, after the write
};

struct ForgetReport {
  std::int64_t experiences_removed = 0;
  std::int64_t aggregates_removed = 0;
  std::int64_t evaluations_recomputed = 0;
  std::int64_t evaluations_removed = 0;  // evaluations left without contributions
  std::vector<EvaluationRecord> evaluations;  // recomputed ones, after the write
};

struct EvaluationFilter {
  std::string setup;          // empty: all; otherwise SetupMatches(setup, evaluation setup)
  std::string configuration;  // empty: all; a name of the configuration
  std::int64_t offset = 0;
  std::int64_t limit = -1;    // -1: no limit
};

class Store {
 public:
  virtual ~Store() = default;

  // The library's UUID (created with the database) and its schema (migration) version.
  virtual const std::string& uuid() const = 0;
  virtual int schema_version() const = 0;
  virtual const std::string& location() const = 0;  // path or URL, for messages

  // Case bases, in name order.
  virtual Result<std::vector<Schema>> ListCaseBases() = 0;
  virtual Result<Schema> GetCaseBase(const std::string& casebase) = 0;  // kNotFound
  virtual Status CreateCaseBase(const Schema& schema) = 0;  // validates; kConflict when known
  // Schema growth (SPEC section 3): appends a feature; existing ones never change.
  virtual Status AddStateFeature(const std::string& casebase, const StateFeature& feature) = 0;
  virtual Status AddPerformanceFeature(const std::string& casebase,
                                       const PerformanceFeature& feature) = 0;

  // Behaviors and configurations (validated; a configuration's behaviors must be known).
  virtual Result<PutReport> PutBehavior(const std::string& casebase, const Behavior& behavior,
                                        NamePolicy policy) = 0;
  virtual Result<Behavior> GetBehavior(const std::string& casebase, const std::string& name) = 0;
  virtual Result<std::vector<Behavior>> ListBehaviors(const std::string& casebase) = 0;
  virtual Result<PutReport> PutConfiguration(const std::string& casebase,
                                             const ConfigurationSpec& configuration,
                                             NamePolicy policy) = 0;
  virtual Result<ConfigurationSpec> GetConfiguration(const std::string& casebase,
                                                     const std::string& name) = 0;
  virtual Result<std::vector<ConfigurationSpec>> ListConfigurations(
      const std::string& casebase) = 0;

  // Appends experiences to the log and updates their evaluations, all or nothing. A known
  // (origin, experience_id) with the same content is a duplicate; with other content the whole
  // call fails with kConflict (details: index). Validation errors carry details.index.
  virtual Result<RecordReport> RecordExperiences(const std::string& casebase,
                                                 const std::vector<Experience>& experiences) = 0;

  // Import and merge: creates missing case bases (an existing one must have the same schema),
  // adds behaviors and configurations by content (kRename on name clashes), and copies
  // contributions by their keys (known keys are duplicates, never counted twice). All or nothing.
  virtual Result<ApplyReport> Apply(const LibraryContent& content) = 0;

  // Everything the library holds (one case base, or all when `casebase` is empty), sorted
  // deterministically: behaviors and configurations by name, experiences by (origin, id),
  // aggregates by digest.
  virtual Result<LibraryContent> Read(const std::string& casebase) = 0;

  // Removes a source's contributions and recomputes the evaluations they touched.
  virtual Result<ForgetReport> Forget(const std::string& casebase, const std::string& source) = 0;

  virtual Result<std::vector<EvaluationRecord>> ListEvaluations(
      const std::string& casebase, const EvaluationFilter& filter) = 0;
  virtual Result<Counts> Count(const std::string& casebase) = 0;

  // Runs `ops` in one transaction (group commit), each op in its own savepoint: an op that
  // fails is rolled back alone and its Status returned at its index; the others commit
  // together. A failure of the commit itself fails the whole call.
  virtual Result<std::vector<Status>> WriteBatch(
      const std::vector<std::function<Status(Store&)>>& ops) = 0;
  // WriteBatch with the operations handed over one at a time: `next` is called until it
  // returns nullptr (it may wait for the next operation to arrive; each pointer, and the
  // function it points to, stays valid and unchanged until WriteBatchFrom returns). Same savepoints, Statuses and failure as WriteBatch. An engine runs
  // each operation as soon as it can: SQLite at once inside the open transaction, so a writer
  // that gathers a batch works on it meanwhile; this default takes them all first, then calls
  // WriteBatch (PostgreSQL, which may retry a whole batch).
  using BatchSource = std::function<const std::function<Status(Store&)>*()>;
  virtual Result<std::vector<Status>> WriteBatchFrom(const BatchSource& next) {
    std::vector<std::function<Status(Store&)>> ops;
    while (const std::function<Status(Store&)>* op = next()) ops.push_back(*op);
    return WriteBatch(ops);
  }

  // A consistent copy of the library at `out_path` (SQLite's online backup), at any time.
  virtual Status Backup(const std::string& out_path) = 0;

  // Moves committed WAL content into the main file (the server calls it when idle). Engines
  // without a WAL to manage keep the default.
  virtual Status Checkpoint() { return Status::Ok(); }

  // How this store's connection makes a commit durable, as the engine reports it (not as it
  // was asked): SQLite's PRAGMA synchronous ("off", "normal", "full", "extra"), PostgreSQL's
  // synchronous_commit ("on", "remote_apply", "remote_write", "local", "off"). For /metrics.
  virtual Result<std::string> SynchronousMode() { return std::string("unknown"); }

  // Change tracking, for libraries that several processes write at once (PostgreSQL): the
  // library counts its write transactions, and the store remembers up to which count its owner
  // has seen every commit, so a server can tell that others changed the library under its
  // query snapshot (server/store_follower.h). Engines with one writer per library (SQLite:
  // the writer lock) keep the defaults: not shared, counter 0, always in sync.
  virtual bool shared() const { return false; }
  // The number of write transactions committed to the library so far (any process).
  virtual Result<std::int64_t> ChangeCounter() { return std::int64_t{0}; }
  // The count up to which this store has seen every commit. Each of its own commits moves it
  // on when no other process committed since the count it had; MarkSynced sets it after its
  // owner re-read the library (to the counter read before that re-reading began).
  virtual std::int64_t synced_changes() const { return 0; }
  virtual void MarkSynced(std::int64_t changes) { (void)changes; }
};

// Opens a library by path (SQLite; PostgreSQL URLs come later). Checks the file
// (`quick_check` for read-only opens), runs migrations for writable opens and refuses a database
// newer than this code or one that is not a bblib library, naming the file.
Result<std::unique_ptr<Store>> OpenStore(const std::string& location, const OpenOptions& options);

// `location` as logs may show it: a PostgreSQL URL without its password (only its scheme when
// built without PostgreSQL), a file path as it is.
std::string RedactedLocation(const std::string& location);

}  // namespace bblib
