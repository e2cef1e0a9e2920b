#include "storage/postgres/pg_store.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "storage/postgres/pg_casebase.h"
#include "storage/postgres/pg_content.h"
#include "storage/postgres/pg_failure.h"
#include "storage/postgres/pg_migrator.h"
#include "storage/sqlite_connection.h"
#include "storage/sqlite_store.h"
#include "storage/uuid.h"

namespace bblib {

namespace {

constexpr int kMaxAttempts = 10;

// A session-level advisory lock on the connection's schema, released on destruction (or by
// the server when the connection breaks).
class SessionLock {
 public:
  explicit SessionLock(pqxx::connection& connection) : connection_(connection) {
    pqxx::nontransaction lock(connection_);
    lock.exec(std::string("SELECT pg_advisory_lock(") + kKey + ")");
  }
  ~SessionLock() {
    try {
      pqxx::nontransaction unlock(connection_);
      unlock.exec(std::string("SELECT pg_advisory_unlock(") + kKey + ")");
    } catch (const std::exception&) {
      // A broken connection has released the lock already.
    }
  }
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

 private:
  static constexpr const char* kKey = "1651076204, hashtext(coalesce(current_schema(), ''))";
  pqxx::connection& connection_;
};

}  // namespace

Result<std::unique_ptr<Store>> PgStore::Open(const std::string& url, const OpenOptions& options) {
  std::unique_ptr<PgStore> store(new PgStore());
  BBLIB_RETURN_IF_ERROR(store->Initialize(url, options));
  return std::unique_ptr<Store>(std::move(store));
}

Status PgStore::Initialize(const std::string& url, const OpenOptions& options) {
  location_ = pg::RedactLocation(url);
  display_ = location_;
  read_only_ = options.read_only;
  lock_timeout_ms_ = options.busy_timeout_ms;
  conninfo_ = pg::WithConnectionDefaults(url, std::max(2, options.busy_timeout_ms / 1000));
  Status opened = Transact(Mode::kSetup, [&](pg::Tx& tx) -> Status {
    BBLIB_ASSIGN_OR_RETURN(int version, pg::ReadSchemaVersion(tx, display_));
    int latest = pg::LatestSchemaVersion();
    if (version == 0 && (read_only_ || !options.create)) {
      return NotFound(display_ + " holds no bblib library");
    }
    if (read_only_) {
      BBLIB_RETURN_IF_ERROR(CheckNotNewer(display_, version, latest));
      if (version < latest) {
        return FailedPrecondition(display_ + " has schema version " + std::to_string(version) +
                                  " and needs migrating to " + std::to_string(latest) +
                                  ": open it for writing once (any bblib write command)");
      }
    } else {
      BBLIB_RETURN_IF_ERROR(pg::Migrate(tx, EmbeddedPgMigrations(), display_));
      // Under Migrate's advisory lock: two servers opening a new library make one UUID.
      BBLIB_ASSIGN_OR_RETURN(std::string uuid, NewUuidV4());
      tx.exec_params(
          "INSERT INTO meta (key, value) VALUES ('uuid', $1), ('created_at_ms', $2) ON "
          "CONFLICT (key) DO NOTHING",
          uuid, std::to_string(NowMs()));
    }
    BBLIB_ASSIGN_OR_RETURN(schema_version_, pg::ReadSchemaVersion(tx, display_));
    pqxx::result r = tx.exec("SELECT value FROM meta WHERE key = 'uuid'");
    if (r.empty()) return DataLoss(display_ + " has no library UUID");
    uuid_ = pg::Text(r[0][0]);
    // Whatever the owner reads from now on includes every commit counted so far.
    synced_ = pg::Int(tx.exec1("SELECT changes FROM writer WHERE id = 1")[0]);
    return Status::Ok();
  });
  // Open: from now on the messages may reach a client (OpenOptions::display_name).
  if (opened.ok() && !options.display_name.empty()) {
    display_ = options.display_name;
    engine_text_ = false;
  }
  return opened;
}

void PgStore::Connect() {
  if (connection_ != nullptr && connection_->is_open()) return;
  connection_.reset();
  auto connection = std::make_unique<pqxx::connection>(conninfo_);
  pqxx::nontransaction setup(*connection);
  // extra_float_digits 3: float8 printed shortest-exact (PostgreSQL 12+) or with 17 digits.
  std::string settings = "SET extra_float_digits = 3; SET lock_timeout = " +
                         std::to_string(std::max(0, lock_timeout_ms_));
  if (conninfo_.find("application_name=") == std::string::npos) {
    settings += "; SET application_name = 'bblib'";
  }
  settings += "; " + pg::DefaultStatementTimeoutSql();  // unless the URL or server set one
  setup.exec(settings);
  setup.commit();
  connection_ = std::move(connection);
}

void PgStore::TakeWriterRow(pg::Tx& tx) {
  writer_changes_ = pg::Int(
      tx.exec1("UPDATE writer SET changes = changes + 1 WHERE id = 1 RETURNING changes")[0]);
  writer_taken_ = true;
  writer_depth_ = depth_;
}

void PgStore::LeaveScope(bool kept) {
  if (writer_taken_ && writer_depth_ >= depth_) {
    if (kept) {
      writer_depth_ = depth_ - 1;  // released into the enclosing scope
    } else {
      writer_taken_ = false;  // ROLLBACK TO SAVEPOINT undid the update and released the row
    }
  }
  --depth_;
}

void PgStore::DropCaches() {
  casebases_.clear();
  configurations_.clear();
  contexts_.clear();
}

Status PgStore::Transact(Mode mode, const std::function<Status(pg::Tx&)>& body) {
  if (mode == Mode::kWrite && read_only_) {
    return FailedPrecondition(display_ + " is open read-only");
  }
  if (batch_ == nullptr) return RunTopLevel(mode, body);
  // Inside WriteBatch: a savepoint. A failure that dooms the transaction is left for
  // WriteBatch (batch_failure_), which aborts and possibly retries the whole batch.
  pg::Tx* outer = batch_;
  Status status;
  bool entered = false;
  try {
    pqxx::subtransaction savepoint(*outer, "bblib");
    batch_ = &savepoint;
    ++depth_;
    entered = true;
    // The batch's first write takes the writer row (kept when this savepoint is released).
    if (mode == Mode::kWrite && !writer_taken_) TakeWriterRow(savepoint);
    status = body(savepoint);
    batch_ = outer;
    if (status.ok()) {
      savepoint.commit();
      LeaveScope(true);
    } else {
      savepoint.abort();
      LeaveScope(false);
      DropCaches();
    }
    return status;
  } catch (...) {
    batch_ = outer;
    if (entered) LeaveScope(false);
    pg::Failure failure = pg::Classify(std::current_exception(), display_, engine_text_);
    DropCaches();
    if (failure.retry || failure.reconnect) {
      batch_failure_ = failure.status;
      batch_retry_ = failure.retry;
    }
    return failure.status;
  }
}

Status PgStore::RunTopLevel(Mode mode, const std::function<Status(pg::Tx&)>& body) {
  std::mt19937 jitter(std::random_device{}());
  for (int attempt = 1;; ++attempt) {
    pg::Failure failure;
    try {
      Connect();
      // Setup (migrations, the UUID) holds a session advisory lock on the schema around its
      // transaction, so servers opening a library together set it up once. Taken before the
      // transaction begins: a transaction processes catalog changes committed by others when
      // it starts, not when an advisory lock it waited for is granted.
      std::optional<SessionLock> setup_lock;
      if (mode == Mode::kSetup) setup_lock.emplace(*connection_);
      writer_taken_ = false;
      depth_ = 0;
      std::unique_ptr<pg::Tx> tx;
      if (mode == Mode::kRead) {
        tx = std::make_unique<pqxx::transaction<pqxx::repeatable_read, pqxx::read_only>>(
            *connection_);
      } else {
        tx = std::make_unique<pqxx::transaction<pqxx::read_committed>>(*connection_);
      }
      // The writer row: serializes writers and counts commits (see the class comment).
      if (mode == Mode::kWrite) TakeWriterRow(*tx);
      Status status = body(*tx);
      if (!status.ok()) {
        tx->abort();
        DropCaches();
        return status;
      }
      tx->commit();
      // An own commit counted writer_changes_: in sync still when nobody committed in between.
      if (writer_taken_ && writer_changes_ - 1 == synced_) synced_ = writer_changes_;
      return Status::Ok();
    } catch (...) {
      failure = pg::Classify(std::current_exception(), display_, engine_text_);
    }
    DropCaches();
    if (failure.reconnect) connection_.reset();
    bool again = failure.retry && attempt < (failure.reconnect ? 2 : kMaxAttempts);
    if (!again) return failure.status;
    if (!failure.reconnect) {
      // Exponential backoff with jitter: 1, 2, 4 ... ms, at most 256 ms.
      int ceiling = 1 << std::min(attempt, 8);
      std::uniform_int_distribution<int> wait(ceiling / 2, ceiling);
      std::this_thread::sleep_for(std::chrono::milliseconds(wait(jitter)));
    }
  }
}

Result<const CaseBaseInfo*> PgStore::CaseBase(pg::Tx& tx, const std::string& name) {
  auto revision = pg::CaseBaseRevision(tx, name);
  if (!revision) {
    casebases_.erase(name);
    return NotFound("case base '" + name + "' does not exist");
  }
  auto found = casebases_.find(name);
  if (found != casebases_.end() && found->second.id == revision->first &&
      found->second.revision == revision->second) {
    return &found->second;
  }
  auto info = pg::LoadCaseBase(tx, name);
  if (!info) return NotFound("case base '" + name + "' does not exist");
  casebases_[name] = std::move(*info);
  return &casebases_[name];
}

std::optional<ConfigRef> PgStore::Configuration(pg::Tx& tx, const CaseBaseInfo& casebase,
                                                const std::string& name) {
  auto& names = configurations_[casebase.id];
  auto found = names.find(name);
  if (found != names.end()) return found->second;
  auto ref = pg::FindConfiguration(tx, casebase.id, name);
  if (ref) names.emplace(name, *ref);
  return ref;
}

Result<std::vector<Status>> PgStore::WriteBatch(
    const std::vector<std::function<Status(Store&)>>& ops) {
  if (read_only_) return FailedPrecondition(display_ + " is open read-only");
  if (batch_ != nullptr) return FailedPrecondition("WriteBatch inside a write batch");
  std::vector<Status> results;
  Status status = RunTopLevel(Mode::kBatch, [&](pg::Tx& tx) -> Status {
    results.clear();
    batch_failure_.reset();
    batch_retry_ = false;
    for (const auto& op : ops) {
      // The op's savepoint, in SQL: a pqxx::subtransaction issues its SAVEPOINT only when a
      // command runs through it, and the op's commands run through nested savepoints.
      tx.exec("SAVEPOINT bblib_op");
      depth_ = 1;
      batch_ = &tx;
      Status result;
      try {
        result = op(*this);
      } catch (const std::exception& e) {
        result = Internal(std::string("a batch operation threw: ") + e.what());
      }
      batch_ = nullptr;
      if (batch_failure_) {
        // The transaction is doomed: abort it and let RunTopLevel retry or report.
        if (batch_retry_) throw pqxx::serialization_failure(batch_failure_->message());
        throw pqxx::broken_connection(batch_failure_->message());
      }
      if (result.ok()) {
        tx.exec("RELEASE SAVEPOINT bblib_op");
      } else {
        tx.exec("ROLLBACK TO SAVEPOINT bblib_op");
        DropCaches();
      }
      LeaveScope(result.ok());
      results.push_back(std::move(result));
    }
    return Status::Ok();
  });
  batch_ = nullptr;
  BBLIB_RETURN_IF_ERROR(status);
  return results;
}

Result<std::int64_t> PgStore::ChangeCounter() {
  std::int64_t changes = 0;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    changes = pg::Int(tx.exec1("SELECT changes FROM writer WHERE id = 1")[0]);
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return changes;
}

Result<std::string> PgStore::SynchronousMode() {
  std::string mode;
  Status done = Transact(Mode::kRead, [&](pg::Tx& tx) -> Status {
    mode = pg::Text(tx.exec1("SHOW synchronous_commit")[0]);
    return Status::Ok();
  });
  if (!done.ok()) return done;
  return mode;
}

Status PgStore::Backup(const std::string& out_path) {
  if (batch_ != nullptr) {
    return FailedPrecondition("cannot back up " + display_ + " inside a write batch");
  }
  BBLIB_ASSIGN_OR_RETURN(LibraryContent content, Read(""));
  std::string temp = out_path + ".tmp";
  std::remove(temp.c_str());
  {
    OpenOptions options;
    BBLIB_ASSIGN_OR_RETURN(auto copy, SqliteStore::Open(temp, options));
    Result<ApplyReport> applied = copy->Apply(content);
    if (!applied.ok()) {
      copy.reset();
      std::remove(temp.c_str());
      return applied.status().Prefixed("backup");
    }
  }
  {
    // The copy is this library: it carries its UUID, as an SQLite backup does.
    BBLIB_ASSIGN_OR_RETURN(auto connection,
                           Connection::Open(temp, SQLITE_OPEN_READWRITE, out_path));
    BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                           connection->Prepare("UPDATE meta SET value = ? WHERE key = 'uuid'"));
    stmt.Bind(1, uuid_);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  for (const char* suffix : {"-wal", "-shm"}) std::remove((temp + suffix).c_str());
  if (std::rename(temp.c_str(), out_path.c_str()) != 0) {
    std::remove(temp.c_str());
    return Internal("cannot move the backup to " + out_path);
  }
  return Status::Ok();
}

}  // namespace bblib
