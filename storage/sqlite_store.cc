#include "storage/sqlite_store.h"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <utility>

#include "storage/file_check.h"
#include "storage/migrator.h"
#include "storage/transaction.h"
#include "storage/uuid.h"
#include "storage/wal_write_buffer.h"

namespace bblib {

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {

// The WAL's bound (OpenOptions::wal_bound_frames, 16 384 by default): pages after which a commit
// runs SQLite's automatic (PASSIVE) checkpoint (PRAGMA wal_autocheckpoint; SQLite's default is
// 1 000), or, with OpenOptions::background_checkpoint (the server), after which the
// WalCheckpointer's thread does it while commits go on (wal_checkpointer.h). A group commit of 32 experiences
// appends about 90 frames (about 2.7 per experience: the rows, their index pages and the touched
// evaluations), so with the default the writer checkpointed inside every ~11th commit under
// load. With 16 384 pages (33 MiB at the 2 KiB pages of new libraries, 64 MiB at 4 KiB) the
// server's idle checkpoint (Checkpoint(), RESTART, after 500 ms without writes) does the work,
// and under continuous load a checkpoint still runs once the WAL passes 16 384 pages (about
// every 6 000 experiences), which bounds the WAL to that size while no reader pins old frames.
// Durability is unchanged: every commit still syncs the WAL (synchronous FULL by default); only
// when the WAL is copied into the main file changes.

// The WAL file is kept and written over, not emptied: the idle checkpoint is RESTART (every
// frame into the main file, and the next commit writes from the start of the same file), and
// PRAGMA journal_size_limit cuts a WAL that has grown past the bound (a reader pinned old
// frames) back to it when it restarts. Overwriting blocks the file already has is cheaper than
// appending new ones: on this machine's ext4, for a group commit's 54 pages, write 35-39 us of
// CPU instead of 66-69, fdatasync 57-64 us instead of 95-120 and 0.30-0.40 ms instead of
// 0.52-0.59 ms of wall time (an append also makes the file system allocate blocks and journal
// the new size); SQLite's documentation says the same of WAL reuse. The file then stays at
// most about the bound (33 MiB at the 2 KiB pages of new libraries); the last connection's
// close still checkpoints and deletes it. (Until session 8 the idle checkpoint was TRUNCATE:
// every burst of writes appended again.)
std::int64_t WalSizeLimit(std::int64_t page_size, int bound_frames) {
  constexpr std::int64_t kWalHeader = 32, kFrameHeader = 24;  // SQLite's WAL format
  return kWalHeader + bound_frames * (page_size + kFrameHeader);
}

// SQLite's WAL hook on the writer's connection with a background checkpointer: after each
// commit, with the WAL's frame count (replaces SQLite's automatic checkpoint).
int CheckpointHook(void* checkpointer, sqlite3* db, const char* name, int frames) {
  if (name != nullptr && std::strcmp(name, "main") == 0) {
    static_cast<WalCheckpointer*>(checkpointer)->Committed(db, frames);
  }
  return SQLITE_OK;
}

bool Exists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0;
}

// A file: URI for `path` (RFC 3986 percent-encoding of the characters SQLite's URI parser
// treats specially).
std::string FileUri(const std::string& path) {
  std::string out = "file:";
  for (char c : path) {
    if (c == '%' || c == '?' || c == '#' || c == '&' || c == '=') {
      char hex[4];
      std::snprintf(hex, sizeof(hex), "%%%02X", static_cast<unsigned char>(c));
      out += hex;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

Result<std::unique_ptr<Store>> SqliteStore::Open(const std::string& path,
                                                 const OpenOptions& options) {
  std::unique_ptr<SqliteStore> store(new SqliteStore());
  BBLIB_RETURN_IF_ERROR(store->Initialize(path, options));
  return std::unique_ptr<Store>(std::move(store));
}

SqliteStore::~SqliteStore() {
  if (checkpointer_ != nullptr && connection_ != nullptr) {
    sqlite3_wal_hook(connection_->get(), nullptr, nullptr);
  }
  checkpointer_.reset();  // joins its thread and closes its connection first
}

Status SqliteStore::Initialize(const std::string& path, const OpenOptions& options) {
  path_ = path;
  if (options.wal_bound_frames <= 0) {
    return InvalidArgument("the WAL bound must be a positive number of frames");
  }
  read_only_ = options.read_only;
  const int page = options.page_size;
  if (page < 512 || page > 65536 || (page & (page - 1)) != 0) {
    return InvalidArgument("page size " + std::to_string(page) +
                           " is not a power of two from 512 to 65536");
  }
  bool memory = path == ":memory:";
  bool exists = memory || Exists(path);
  if (!exists && (read_only_ || !options.create)) return NotFound(path + " does not exist");
  if (options.hold_writer_lock && !read_only_ && !memory) {
    BBLIB_ASSIGN_OR_RETURN(lock_, WriterLock::Acquire(path));
  }
  if (exists && !memory) BBLIB_RETURN_IF_ERROR(CheckSqliteHeader(path));
  if (read_only_) {
    // Without a -wal file the database is self-contained: open it immutable, so reading an
    // input creates no -wal or -shm next to it (docs/storage_format.md).
    std::string uri = FileUri(path) + "?mode=ro";
    if (!Exists(path + "-wal")) uri += "&immutable=1";
    BBLIB_ASSIGN_OR_RETURN(connection_, Connection::Open(uri, SQLITE_OPEN_READONLY, path));
  } else {
    int flags = SQLITE_OPEN_READWRITE | (options.create ? SQLITE_OPEN_CREATE : 0);
    // A transaction's WAL frames in one write instead of two per frame (wal_write_buffer.h).
    BBLIB_ASSIGN_OR_RETURN(connection_, Connection::Open(path, flags, path,
                                                         memory ? nullptr : WalWriteBufferVfs()));
  }
  sqlite3_busy_timeout(connection_->get(), options.busy_timeout_ms);
  bool is_new = false;
  BBLIB_RETURN_IF_ERROR(CheckApplicationId(connection_.get(), &is_new));
  if (read_only_) {
    if (is_new) return DataLoss(path + " is not a bblib library");
    BBLIB_ASSIGN_OR_RETURN(auto check, connection_->QueryTexts("PRAGMA quick_check"));
    if (check.size() != 1 || check[0] != "ok") {
      return DataLoss(path + " is corrupt (quick_check: " +
                      (check.empty() ? std::string("no answer") : check[0]) + ")");
    }
    BBLIB_ASSIGN_OR_RETURN(std::int64_t version, connection_->QueryInt("PRAGMA user_version"));
    BBLIB_RETURN_IF_ERROR(CheckNotNewer(path, version, LatestSchemaVersion()));
    if (version < LatestSchemaVersion()) {
      return FailedPrecondition(path + " has schema version " + std::to_string(version) +
                                " and needs migrating to " +
                                std::to_string(LatestSchemaVersion()) +
                                ": open it for writing once (any bblib write command)");
    }
    schema_version_ = static_cast<int>(version);
  } else {
    BBLIB_RETURN_IF_ERROR(connection_->Exec("PRAGMA foreign_keys = ON"));
    if (is_new) {
      // Before anything is written: the page size is fixed when the first page is (an option
      // checked above, not a value from input).
      BBLIB_RETURN_IF_ERROR(
          connection_->Exec("PRAGMA page_size = " + std::to_string(options.page_size)));
      // A constant of the code, not a value from input.
      BBLIB_RETURN_IF_ERROR(
          connection_->Exec("PRAGMA application_id = " + std::to_string(kApplicationId)));
    }
    if (!memory) {
      BBLIB_ASSIGN_OR_RETURN(auto mode, connection_->QueryTexts("PRAGMA journal_mode = WAL"));
      if (mode.empty() || mode[0] != "wal") return Internal(path + ": cannot enable WAL mode");
      BBLIB_RETURN_IF_ERROR(connection_->Exec("PRAGMA wal_autocheckpoint = " +
                                              std::to_string(options.wal_bound_frames)));
      BBLIB_ASSIGN_OR_RETURN(std::int64_t page_size, connection_->QueryInt("PRAGMA page_size"));
      BBLIB_RETURN_IF_ERROR(connection_->Exec("PRAGMA journal_size_limit = " +
                                              std::to_string(WalSizeLimit(page_size, options.wal_bound_frames))));
    }
    BBLIB_RETURN_IF_ERROR(connection_->Exec(options.sync == SyncMode::kFull
                                                ? "PRAGMA synchronous = FULL"
                                                : "PRAGMA synchronous = NORMAL"));
    BBLIB_RETURN_IF_ERROR(Migrate(connection_.get(), EmbeddedMigrations()));
    BBLIB_RETURN_IF_ERROR(CreateMeta());
    BBLIB_ASSIGN_OR_RETURN(std::int64_t version, connection_->QueryInt("PRAGMA user_version"));
    schema_version_ = static_cast<int>(version);
    if (options.background_checkpoint && !memory) {
      // After every PRAGMA above: PRAGMA wal_autocheckpoint would replace the hook.
      BBLIB_ASSIGN_OR_RETURN(checkpointer_, WalCheckpointer::Start(path, WalWriteBufferVfs(),
                                                                   options.wal_bound_frames));
      sqlite3_wal_hook(connection_->get(), CheckpointHook, checkpointer_.get());
    }
  }
  BBLIB_ASSIGN_OR_RETURN(Statement stmt,
                         connection_->Prepare("SELECT value FROM meta WHERE key = 'uuid'"));
  BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return DataLoss(path + " has no library UUID");
  uuid_ = stmt.Text(0);
  // Open: from now on the messages may reach a client (OpenOptions::display_name).
  if (!options.display_name.empty()) connection_->set_display(options.display_name);
  return Status::Ok();
}

Status SqliteStore::CreateMeta() {
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_ASSIGN_OR_RETURN(Statement find,
                         connection_->Prepare("SELECT count(*) FROM meta WHERE key = 'uuid'"));
  BBLIB_ASSIGN_OR_RETURN(bool row, find.Step());
  if (row && find.Int(0) == 1) return scope.Commit();
  BBLIB_ASSIGN_OR_RETURN(std::string uuid, NewUuidV4());
  BBLIB_ASSIGN_OR_RETURN(Statement insert,
                         connection_->Prepare("INSERT INTO meta (key, value) VALUES (?, ?)"));
  insert.Bind(1, std::string_view("uuid")).Bind(2, uuid);
  BBLIB_RETURN_IF_ERROR(insert.Run());
  BBLIB_ASSIGN_OR_RETURN(Statement created,
                         connection_->Prepare("INSERT INTO meta (key, value) VALUES (?, ?)"));
  created.Bind(1, std::string_view("created_at_ms")).Bind(2, std::to_string(NowMs()));
  BBLIB_RETURN_IF_ERROR(created.Run());
  return scope.Commit();
}

Status SqliteStore::RefreshCaches() {
  bool stale = connection_->rollbacks != seen_rollbacks_;
  seen_rollbacks_ = connection_->rollbacks;
  if (!(in_batch_ && batch_version_checked_)) {
    BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection_->Prepare("PRAGMA data_version"));
    BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
    std::int64_t version = row ? stmt.Int(0) : -1;
    if (version != seen_data_version_) stale = true;
    seen_data_version_ = version;
    batch_version_checked_ = in_batch_;
  }
  if (stale) {
    casebases_.clear();
    configurations_.clear();
    contexts_.clear();
    evaluations_.clear();
    next_contribution_id_ = 0;
  }
  return Status::Ok();
}

Result<const CaseBaseInfo*> SqliteStore::CaseBase(const std::string& name) {
  auto found = casebases_.find(name);
  if (found != casebases_.end()) return &found->second;
  BBLIB_ASSIGN_OR_RETURN(auto info, LoadCaseBase(connection_.get(), name));
  if (!info) return NotFound("case base '" + name + "' does not exist");
  return &casebases_.emplace(name, std::move(*info)).first->second;
}

Result<const ConfigRef*> SqliteStore::Configuration(const CaseBaseInfo& casebase,
                                                    const std::string& name) {
  auto& names = configurations_[casebase.id];
  auto found = names.find(name);
  if (found != names.end()) return &found->second;
  BBLIB_ASSIGN_OR_RETURN(auto ref, FindConfiguration(connection_.get(), casebase.id, name));
  if (!ref) return static_cast<const ConfigRef*>(nullptr);
  return &names.emplace(name, std::move(*ref)).first->second;
}

Status SqliteStore::RequireWritable() const {
  if (read_only_) return FailedPrecondition(connection_->display() + " is open read-only");
  return Status::Ok();
}

Status SqliteStore::Checkpoint() {
  if (read_only_) return Status::Ok();  // a reader has nothing to move
  if (connection_->InTransaction()) {
    return FailedPrecondition("cannot checkpoint " + connection_->display() +
                              " inside a write batch");
  }
  // RESTART, not TRUNCATE: the next commit writes over the file (WalSizeLimit above). Answers
  // (busy, wal frames, checkpointed frames); busy = 1 means readers kept part of it.
  BBLIB_ASSIGN_OR_RETURN(auto rows, connection_->QueryTexts("PRAGMA wal_checkpoint(RESTART)"));
  return Status::Ok();
}

Result<std::string> SqliteStore::SynchronousMode() {
  BBLIB_ASSIGN_OR_RETURN(std::int64_t level, connection_->QueryInt("PRAGMA synchronous"));
  static constexpr const char* kLevels[] = {"off", "normal", "full", "extra"};
  if (level < 0 || level > 3) return Internal("PRAGMA synchronous answered " + std::to_string(level));
  return std::string(kLevels[level]);
}

Status SqliteStore::Backup(const std::string& out_path) {
  if (connection_->InTransaction()) {
    return FailedPrecondition("cannot back up " + connection_->display() + " inside a write batch");
  }
  if (out_path == path_) return InvalidArgument("the backup would overwrite " + path_);
  std::string temp = out_path + ".tmp";
  std::remove(temp.c_str());
  {
    BBLIB_ASSIGN_OR_RETURN(auto dest, Connection::Open(temp, SQLITE_OPEN_READWRITE |
                                                                 SQLITE_OPEN_CREATE, out_path));
    // One step copies everything within one read snapshot of the source; in WAL mode writers
    // on other connections go on meanwhile.
    sqlite3_backup* raw = sqlite3_backup_init(dest->get(), "main", connection_->get(), "main");
    if (raw == nullptr) return dest->Error(sqlite3_errcode(dest->get()));
    int rc = sqlite3_backup_step(raw, -1);
    int finish = sqlite3_backup_finish(raw);
    if (rc != SQLITE_DONE) {
      std::remove(temp.c_str());
      return SqliteStatus(rc, sqlite3_errstr(rc), connection_->display()).Prefixed("backup");
    }
    if (finish != SQLITE_OK) {
      std::remove(temp.c_str());
      return dest->Error(finish).Prefixed("backup");
    }
  }
  if (std::rename(temp.c_str(), out_path.c_str()) != 0) {
    std::remove(temp.c_str());
    return Internal("cannot move the backup to " + out_path);
  }
  return Status::Ok();
}

}  // namespace bblib
