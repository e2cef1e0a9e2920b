// The WAL write buffer (storage/wal_write_buffer.h) under failing writes and crashes: a pwrite
// that fails while a commit is written (the commit's frames, or a frame header SQLite rewrites
// after the commit page under synchronous NORMAL) fails that COMMIT; a failure the shim cannot
// report (at xShmBarrier) fails every later write and sync; a process that dies right after
// COMMIT (synchronous NORMAL, no sync) keeps every commit; the shim's out of memory is an SQLite
// error, not an exception through SQLite, and its buffer's memory above 1 MiB is released after
// a flush. Failures are the unix VFS's own pwrite64 replaced through xSetSystemCall, restored
// afterwards, and this binary's operator new (which only the shim's buffer calls with 2+ MiB).
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "storage/sqlite_connection.h"
#include "storage/wal_write_buffer.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing_alloc {
// Allocations of at least 2 MiB through operator new: counted, and refused while `fail_big`.
constexpr std::size_t kBig = std::size_t{2} << 20;
bool fail_big = false;
long long big_allocations = 0;
}  // namespace bblib::testing_alloc

[[gnu::noinline]] void* operator new(std::size_t n) {
  if (n >= bblib::testing_alloc::kBig) {
    if (bblib::testing_alloc::fail_big) throw std::bad_alloc();
    ++bblib::testing_alloc::big_allocations;
  }
  // malloc, as libstdc++'s own operator new: its operator delete (free) stays the matching one.
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

namespace bblib {
namespace {

constexpr off_t kFrameBytes = 24 + 4096;  // header and page at the default page size

// What the replaced pwrite64 fails: nothing, every call, or (once) the 24-byte header write of
// the last frame in the file: walRewriteChecksums rewriting the commit frame after its page.
enum class Fault { kNone, kEveryWrite, kLastFrameHeader };
Fault g_fault = Fault::kNone;
int g_failed = 0;
sqlite3_syscall_ptr g_pwrite64 = nullptr;

using Pwrite64 = ssize_t (*)(int, const void*, size_t, off_t);
static_assert(sizeof(off_t) == 8, "pwrite64's offset");

bool ShouldFail(int fd, size_t n, off_t offset) {
  if (g_fault == Fault::kEveryWrite) return true;
  if (g_fault != Fault::kLastFrameHeader || n != 24) return false;
  struct stat st {};
  if (fstat(fd, &st) != 0 || st.st_size != offset + kFrameBytes) return false;
  g_fault = Fault::kNone;
  return true;
}

ssize_t FailingPwrite64(int fd, const void* data, size_t n, off_t offset) {
  if (ShouldFail(fd, n, offset)) {
    ++g_failed;
    errno = EIO;
    return -1;
  }
  return reinterpret_cast<Pwrite64>(g_pwrite64)(fd, data, n, offset);
}

// Replaces the default (unix) VFS's pwrite64 for its lifetime; `failed()` counts the failures.
class PwriteFault {
 public:
  explicit PwriteFault(Fault fault) : vfs_(sqlite3_vfs_find(nullptr)) {
    g_pwrite64 = vfs_->xGetSystemCall(vfs_, "pwrite64");
    EXPECT_NE(g_pwrite64, nullptr) << "this SQLite does not write with pwrite64";
    g_fault = fault;
    g_failed = 0;
    EXPECT_EQ(vfs_->xSetSystemCall(vfs_, "pwrite64",
                                   reinterpret_cast<sqlite3_syscall_ptr>(&FailingPwrite64)),
              SQLITE_OK);
  }
  ~PwriteFault() {
    vfs_->xSetSystemCall(vfs_, "pwrite64", g_pwrite64);
    g_fault = Fault::kNone;
  }
  PwriteFault(const PwriteFault&) = delete;
  PwriteFault& operator=(const PwriteFault&) = delete;
  int failed() const { return g_failed; }

 private:
  sqlite3_vfs* vfs_;
};

std::unique_ptr<Connection> MustOpen(const std::string& path, const char* vfs) {
  auto c = Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, path, vfs);
  return c.ok() ? std::move(*c) : nullptr;
}

// A shim writer in WAL mode, synchronous NORMAL, no automatic checkpoint, with table t.
std::unique_ptr<Connection> OpenWriter(const std::string& path) {
  auto c = MustOpen(path, WalWriteBufferVfs());
  if (c == nullptr) return nullptr;
  auto mode = c->QueryTexts("PRAGMA journal_mode = WAL");
  if (!mode.ok() || mode->empty() || mode->front() != "wal") return nullptr;
  for (const char* sql : {"PRAGMA synchronous = NORMAL", "PRAGMA wal_autocheckpoint = 0",
                          "CREATE TABLE IF NOT EXISTS t (id INTEGER PRIMARY KEY, body BLOB)"}) {
    if (!c->Exec(sql).ok()) return nullptr;
  }
  return c;
}

// Inserts rows first.. first+n-1 (about a page each) in the open transaction.
bool Insert(Connection& c, int first, int n) {
  for (int i = first; i < first + n; ++i) {
    auto stmt = c.Prepare("INSERT INTO t (id, body) VALUES (?, randomblob(3000))");
    if (!stmt.ok()) return false;
    stmt->Bind(1, i);
    if (!stmt->Run().ok()) return false;
  }
  return true;
}

bool Commit(Connection& c, int first, int n) {
  return c.Exec("BEGIN IMMEDIATE").ok() && Insert(c, first, n) && c.Exec("COMMIT").ok();
}

// With cache_size 10: 300 rows spill the page cache to the WAL, and the update writes spilled
// pages again, so the commit rewrites frames and then their checksums (walRewriteChecksums).
bool BeginSpilledAndRedirtied(Connection& c, int first) {
  return c.Exec("PRAGMA cache_size = 10").ok() && c.Exec("BEGIN IMMEDIATE").ok() &&
         Insert(c, first, 300) &&
         c.Exec("UPDATE t SET body = randomblob(3000) WHERE id < " + std::to_string(first + 50))
             .ok();
}

std::int64_t Rows(Connection& c) {
  auto n = c.QueryInt("SELECT count(*) FROM t");
  return n.ok() ? *n : -1;
}

std::string IntegrityCheck(Connection& c) {
  auto rows = c.QueryTexts("PRAGMA integrity_check");
  if (!rows.ok()) return rows.status().ToString();
  return rows->empty() ? "no rows" : rows->front();
}

// Closes without the checkpoint, so the next open recovers from the WAL (as after a crash).
void CloseKeepingWal(std::unique_ptr<Connection>& c) {
  ASSERT_EQ(sqlite3_db_config(c->get(), SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr), SQLITE_OK);
  c.reset();
}

// Reopens with the default VFS (a new wal-index from the WAL) and checks the rows.
void ExpectRecovered(const std::string& path, std::int64_t rows) {
  auto reopened = MustOpen(path, nullptr);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(IntegrityCheck(*reopened), "ok");
  EXPECT_EQ(Rows(*reopened), rows);
}

// The commit frame is complete when its page is written: a failing write of the transaction's
// frames is that COMMIT's error (without the detection it went unreported at xShmBarrier).
TEST(WalWriteBufferFaultTest, FailingWriteOfTheCommitsFramesFailsTheCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("commit.db");
  auto writer = OpenWriter(path);
  ASSERT_NE(writer, nullptr);
  ASSERT_TRUE(Commit(*writer, 0, 40));
  ASSERT_TRUE(writer->Exec("BEGIN IMMEDIATE").ok());
  ASSERT_TRUE(Insert(*writer, 100, 40));
  Status commit = Status::Ok();
  {
    PwriteFault fault(Fault::kEveryWrite);
    commit = writer->Exec("COMMIT");
    EXPECT_GE(fault.failed(), 1);
  }
  EXPECT_FALSE(commit.ok()) << "COMMIT acknowledged frames that were never written";
  if (sqlite3_get_autocommit(writer->get()) == 0) {
    ASSERT_TRUE(writer->Exec("ROLLBACK").ok());
  }
  ASSERT_TRUE(Commit(*writer, 1000, 3)) << "the writer goes on after the failed commit";
  EXPECT_EQ(Rows(*writer), commit.ok() ? 83 : 43);
  CloseKeepingWal(writer);
  ExpectRecovered(path, commit.ok() ? 83 : 43);
}

// Under NORMAL nothing syncs after the commit page, so the commit frame's rewritten header
// reached the file only at xShmBarrier, whose error was lost: COMMIT succeeded and recovery
// dropped the transaction. Written through, its failure fails the COMMIT.
TEST(WalWriteBufferFaultTest, FailingChecksumRewriteAfterTheCommitPageFailsTheCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("rewrite.db");
  auto writer = OpenWriter(path);
  ASSERT_NE(writer, nullptr);
  ASSERT_TRUE(Commit(*writer, 0, 10));
  ASSERT_TRUE(BeginSpilledAndRedirtied(*writer, 1000));
  const WalWriteBufferCounters before = WalWriteBufferStats();
  Status commit = Status::Ok();
  {
    PwriteFault fault(Fault::kLastFrameHeader);
    commit = writer->Exec("COMMIT");
    EXPECT_EQ(fault.failed(), 1) << "the commit frame's header was not rewritten";
  }
  EXPECT_GT(WalWriteBufferStats().direct_writes - before.direct_writes, 0);
  EXPECT_FALSE(commit.ok()) << "COMMIT succeeded without its commit frame's final header";
  std::int64_t acknowledged = commit.ok() ? 310 : 10;
  if (sqlite3_get_autocommit(writer->get()) == 0) {
    ASSERT_TRUE(writer->Exec("ROLLBACK").ok());
  }
  ASSERT_TRUE(Commit(*writer, 5000, 3));
  acknowledged += 3;
  EXPECT_EQ(Rows(*writer), acknowledged);
  CloseKeepingWal(writer);
  ExpectRecovered(path, acknowledged);
}

// A write the shim could not report (at the database file's xShmBarrier, which returns nothing)
// fails every later write and sync of that WAL, so nothing more is acknowledged on it.
TEST(WalWriteBufferFaultTest, FailedBarrierFlushFailsLaterWritesAndSyncs) {
  testing::TempDir dir;
  const std::string path = dir.File("barrier.db");
  auto writer = OpenWriter(path);
  ASSERT_NE(writer, nullptr);
  ASSERT_TRUE(Commit(*writer, 0, 5));
  ASSERT_TRUE(writer->Exec("BEGIN IMMEDIATE").ok());  // holds WAL_WRITE_LOCK
  sqlite3_file* wal = nullptr;
  sqlite3_file* db = nullptr;
  ASSERT_EQ(sqlite3_file_control(writer->get(), "main", SQLITE_FCNTL_JOURNAL_POINTER, &wal),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_file_control(writer->get(), "main", SQLITE_FCNTL_FILE_POINTER, &db),
            SQLITE_OK);
  ASSERT_NE(wal, nullptr);
  ASSERT_NE(db, nullptr);
  sqlite3_int64 size = 0;
  ASSERT_EQ(wal->pMethods->xFileSize(wal, &size), SQLITE_OK);
  const char header[24] = {};  // past the last frame: buffered, never part of a valid frame
  ASSERT_EQ(wal->pMethods->xWrite(wal, header, 24, size), SQLITE_OK);
  {
    PwriteFault fault(Fault::kEveryWrite);
    db->pMethods->xShmBarrier(db);
    EXPECT_EQ(fault.failed(), 1);
  }
  EXPECT_EQ(wal->pMethods->xWrite(wal, header, 24, size), SQLITE_IOERR_WRITE);
  EXPECT_EQ(wal->pMethods->xSync(wal, SQLITE_SYNC_NORMAL), SQLITE_IOERR_WRITE);
  EXPECT_FALSE(Insert(*writer, 100, 1) && writer->Exec("COMMIT").ok());
  if (sqlite3_get_autocommit(writer->get()) == 0) (void)writer->Exec("ROLLBACK");
  writer.reset();  // its checkpoint fails (the WAL's sync): the WAL stays
  ExpectRecovered(path, 5);
}

// A transaction of 3.3 MB of frames grows the buffer past 2 MiB at its commit: refused, that is
// the COMMIT's error (SQLITE_IOERR_NOMEM, reported as NOMEM), and the connection goes on. In a
// child: an exception through SQLite's C frames would abort it.
TEST(WalWriteBufferFaultTest, OutOfMemoryInTheBufferIsAnSqliteError) {
  testing::TempDir dir;
  const std::string path = dir.File("nomem.db");
  {
    auto writer = OpenWriter(path);
    ASSERT_NE(writer, nullptr);
    ASSERT_TRUE(Commit(*writer, 0, 10));
  }
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 0;
    try {
      auto writer = OpenWriter(path);
      if (writer == nullptr || !writer->Exec("BEGIN IMMEDIATE").ok() ||
          !Insert(*writer, 1000, 800)) {
        _exit(2);
      }
      testing_alloc::fail_big = true;
      const bool committed = writer->Exec("COMMIT").ok();
      testing_alloc::fail_big = false;
      if (committed) _exit(3);
      if (sqlite3_get_autocommit(writer->get()) == 0 && !writer->Exec("ROLLBACK").ok()) _exit(4);
      if (!Commit(*writer, 5000, 3)) _exit(5);
      writer.reset();
    } catch (...) {
      code = 6;  // an exception came out of SQLite
    }
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died: status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ExpectRecovered(path, 13);
}

// After a flush the buffer keeps at most 1 MiB: a second large transaction grows it again.
TEST(WalWriteBufferFaultTest, BufferMemoryAboveOneMebibyteIsReleasedAfterAFlush) {
  testing::TempDir dir;
  const std::string path = dir.File("capacity.db");
  auto writer = OpenWriter(path);
  ASSERT_NE(writer, nullptr);
  const long long before = testing_alloc::big_allocations;
  ASSERT_TRUE(Commit(*writer, 0, 800));
  const long long first = testing_alloc::big_allocations;
  EXPECT_GE(first - before, 1) << "the buffer never grew past 2 MiB";
  ASSERT_TRUE(Commit(*writer, 1000, 800));
  EXPECT_GE(testing_alloc::big_allocations - first, 1) << "the buffer kept its 4 MiB";
  EXPECT_EQ(Rows(*writer), 1600);
}

// A child commits under NORMAL (no sync) and dies right after its last COMMIT, by _exit or by
// SIGKILL; every commit it made is in the WAL (the page cache survives the process).
class WalWriteBufferCrashTest : public ::testing::TestWithParam<bool> {};

// The child's work; returns its exit code (no gtest in the child).
int CommitAndDie(const std::string& path, bool sigkill) {
  auto writer = OpenWriter(path);
  if (writer == nullptr) return 2;
  for (int k = 0; k < 3; ++k) {
    if (!Commit(*writer, 100 + 40 * k, 40)) return 3;
  }
  if (!BeginSpilledAndRedirtied(*writer, 1000) || !writer->Exec("COMMIT").ok()) return 4;
  if (sigkill) kill(getpid(), SIGKILL);
  _exit(0);
}

TEST_P(WalWriteBufferCrashTest, EveryCommitSurvivesTheProcess) {
  const bool sigkill = GetParam();
  testing::TempDir dir;
  const std::string path = dir.File("crash.db");
  {
    auto writer = OpenWriter(path);
    ASSERT_NE(writer, nullptr);
    ASSERT_TRUE(Commit(*writer, 0, 10));
  }
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(CommitAndDie(path, sigkill));
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  if (sigkill) {
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "status " << status;
  } else {
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  }
  struct stat st {};
  ASSERT_EQ(stat((path + "-wal").c_str(), &st), 0) << "no WAL left to recover from";
  ExpectRecovered(path, 10 + 3 * 40 + 300);
}

std::string DeathName(const ::testing::TestParamInfo<bool>& param) {
  return param.param ? "Sigkill" : "Exit";
}
INSTANTIATE_TEST_SUITE_P(Death, WalWriteBufferCrashTest, ::testing::Values(false, true),
                         DeathName);

}  // namespace
}  // namespace bblib
