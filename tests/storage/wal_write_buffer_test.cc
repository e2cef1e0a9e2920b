// The WAL write buffer (storage/wal_write_buffer.h): a writer through the shim makes one file
// write per 64 KiB of a committed transaction instead of two per frame, and every commit is in
// the file the moment it is committed (written by its commit frame, not by the xShmBarrier
// safety net), for a connection that does not use the shim (the server's readers): with
// synchronous NORMAL (no sync at commit), across a rolled-back savepoint, a transaction larger
// than the buffer, and a checkpoint that resets the WAL. A rolled-back spilled transaction never
// reaches the file after its lock is released; a restarted WAL over a longer old one recovers;
// without power-safe overwrite nothing is buffered. The file is intact afterwards
// (integrity_check, every row after close and reopen, with recovery from the WAL where kept).
// Failing writes and crashes: wal_write_buffer_fault_test.cc.
#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "storage/sqlite_connection.h"
#include "storage/wal_write_buffer.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

std::unique_ptr<Connection> MustOpen(const std::string& path, const char* vfs) {
  auto c = Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, path, vfs);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? std::move(*c) : nullptr;
}

// Closes `c` without its checkpoint, so the WAL stays and the next open recovers from it.
void CloseKeepingWal(std::unique_ptr<Connection>& c) {
  ASSERT_EQ(sqlite3_db_config(c->get(), SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr), SQLITE_OK);
  c.reset();
}

std::int64_t Rows(Connection& c) {
  auto n = c.QueryInt("SELECT count(*) FROM t");
  return n.ok() ? *n : -1;
}

// The first row of a pragma's answer, or the error.
std::string First(Connection& c, const std::string& sql) {
  auto rows = c.QueryTexts(sql);
  if (!rows.ok()) return rows.status().ToString();
  return rows->empty() ? "no rows" : rows->front();
}

// A writer through the shim on `uri` in WAL mode with `synchronous` ("" keeps the default), no
// automatic checkpoint, and the table t; null (with a test failure) when any step fails.
std::unique_ptr<Connection> OpenWalWriter(const std::string& uri, const std::string& synchronous) {
  const char* vfs = WalWriteBufferVfs();
  EXPECT_NE(vfs, nullptr);
  if (vfs == nullptr) return nullptr;
  auto writer = MustOpen(uri, vfs);
  if (writer == nullptr) return nullptr;
  EXPECT_EQ(First(*writer, "PRAGMA journal_mode = WAL"), "wal");
  std::vector<std::string> steps = {"PRAGMA wal_autocheckpoint = 0",
                                    "CREATE TABLE t (id INTEGER PRIMARY KEY, body BLOB)"};
  if (!synchronous.empty()) steps.insert(steps.begin(), "PRAGMA synchronous = " + synchronous);
  for (const std::string& sql : steps) {
    Status done = writer->Exec(sql);
    EXPECT_TRUE(done.ok()) << sql << ": " << done.ToString();
    if (!done.ok()) return nullptr;
  }
  return writer;
}

// Inserts `n` rows with a 3 000-byte blob each (about one page per row) in one transaction.
void InsertRows(Connection& c, int first, int n) {
  ASSERT_TRUE(c.Exec("BEGIN IMMEDIATE").ok());
  for (int i = first; i < first + n; ++i) {
    auto stmt = c.Prepare("INSERT INTO t (id, body) VALUES (?, randomblob(3000))");
    ASSERT_TRUE(stmt.ok());
    stmt->Bind(1, i);
    ASSERT_TRUE(stmt->Run().ok());
  }
  ASSERT_TRUE(c.Exec("COMMIT").ok());
}

class WalWriteBufferTest : public ::testing::TestWithParam<const char*> {};

TEST_P(WalWriteBufferTest, EveryCommitIsInTheFileAtOnceWithOneWrite) {
  testing::TempDir dir;
  const std::string path = dir.File("wal.db");
  auto writer = OpenWalWriter(path, GetParam());
  ASSERT_NE(writer, nullptr);
  auto reader = MustOpen(path, nullptr);  // the default VFS, as the server's readers
  ASSERT_NE(reader, nullptr);

  int rows = 0;
  // Commits of 40 rows (40-41 frames of 4 120 bytes, 80 SQLite writes each): one file write per
  // 64 KiB of frames, 3 per commit.
  constexpr long long kMaxWrites = (41 * (4096 + 24)) / 65536 + 1;
  for (int k = 0; k < 5; ++k) {
    WalWriteBufferCounters before = WalWriteBufferStats();
    InsertRows(*writer, rows, 40);
    rows += 40;
    WalWriteBufferCounters after = WalWriteBufferStats();
    EXPECT_GE(after.sqlite_writes - before.sqlite_writes, 80);
    // The commit frame wrote the transaction out, not the barrier before the wal-index update.
    EXPECT_EQ(after.barrier_flushes - before.barrier_flushes, 0) << "commit " << k;
    // The first commit on a new WAL also writes its header (synced on its own with FULL).
    EXPECT_LE(after.file_writes - before.file_writes, kMaxWrites + (k == 0 ? 1 : 0));
    EXPECT_EQ(Rows(*reader), rows) << "commit " << k << " not visible to another connection";
  }

  // A rolled-back savepoint inside a transaction leaves only the rest.
  ASSERT_TRUE(writer->Exec("BEGIN IMMEDIATE").ok());
  ASSERT_TRUE(writer->Exec("INSERT INTO t (id, body) VALUES (1000, randomblob(3000))").ok());
  ASSERT_TRUE(writer->Exec("SAVEPOINT s").ok());
  ASSERT_TRUE(writer->Exec("INSERT INTO t (id, body) VALUES (1001, randomblob(3000))").ok());
  ASSERT_TRUE(writer->Exec("ROLLBACK TO s").ok());
  ASSERT_TRUE(writer->Exec("RELEASE s").ok());
  ASSERT_TRUE(writer->Exec("COMMIT").ok());
  ++rows;
  EXPECT_EQ(Rows(*reader), rows);

  // A transaction larger than the buffer (4 MiB; SQLite also spills its page cache to the WAL
  // before the commit, and writes again pages it spilled) and a commit after it.
  ASSERT_TRUE(writer->Exec("PRAGMA cache_size = 100").ok());
  const WalWriteBufferCounters before_large = WalWriteBufferStats();
  InsertRows(*writer, 2000, 2500);
  EXPECT_EQ(WalWriteBufferStats().barrier_flushes - before_large.barrier_flushes, 0);
  rows += 2500;
  EXPECT_EQ(Rows(*reader), rows);
  InsertRows(*writer, 10000, 3);
  rows += 3;
  EXPECT_EQ(Rows(*reader), rows);

  // A checkpoint that empties the WAL; the next commits write it from its start again.
  reader.reset();
  auto checkpoint = writer->QueryTexts("PRAGMA wal_checkpoint(TRUNCATE)");
  ASSERT_TRUE(checkpoint.ok()) << checkpoint.status().ToString();
  reader = MustOpen(path, nullptr);
  for (int k = 0; k < 3; ++k) {
    InsertRows(*writer, 20000 + 100 * k, 30);
    rows += 30;
    EXPECT_EQ(Rows(*reader), rows);
  }
  EXPECT_EQ(First(*reader, "PRAGMA integrity_check"), "ok");

  // Close without a checkpoint (the WAL stays), reopen with the default VFS: all there.
  reader.reset();
  CloseKeepingWal(writer);
  auto reopened = MustOpen(path, nullptr);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(Rows(*reopened), rows);
  EXPECT_EQ(First(*reopened, "PRAGMA integrity_check"), "ok");
}

INSTANTIATE_TEST_SUITE_P(Sync, WalWriteBufferTest, ::testing::Values("FULL", "NORMAL"));

// A transaction that spilled its frames into the buffer and rolled back (sqlite3WalUndo writes
// nothing) leaves nothing behind: another writer's commit at the same WAL offsets survives the
// first writer's next read (whose xShmBarrier wrote the buffer out before the fix).
TEST(WalWriteBufferRollbackTest, RolledBackSpillNeverOverwritesAnotherWritersCommit) {
  testing::TempDir dir;
  const std::string path = dir.File("rollback.db");
  auto writer = OpenWalWriter(path, "");
  ASSERT_NE(writer, nullptr);
  InsertRows(*writer, 0, 5);
  // An empty WAL: the rollback then reads the pages it restores from the database file, not
  // from the WAL (a WAL read would write the buffer out while the lock is still held).
  auto checkpoint = writer->QueryTexts("PRAGMA wal_checkpoint(TRUNCATE)");
  ASSERT_TRUE(checkpoint.ok()) << checkpoint.status().ToString();
  ASSERT_TRUE(writer->Exec("PRAGMA cache_size = 10").ok());

  const WalWriteBufferCounters before = WalWriteBufferStats();
  ASSERT_TRUE(writer->Exec("BEGIN IMMEDIATE").ok());
  for (int i = 1000; i < 1300; ++i) {
    ASSERT_TRUE(writer->Exec("INSERT INTO t (id, body) VALUES (" + std::to_string(i) +
                             ", randomblob(3000))").ok());
  }
  ASSERT_TRUE(writer->Exec("ROLLBACK").ok());
  // Spilled frames were still buffered at the end of the transaction (the case under test).
  EXPECT_GT(WalWriteBufferStats().dropped_bytes - before.dropped_bytes, 0);

  auto other = MustOpen(path, nullptr);  // the default VFS, as the sqlite3 CLI
  ASSERT_NE(other, nullptr);
  ASSERT_TRUE(other->Exec("PRAGMA wal_autocheckpoint = 0").ok());
  InsertRows(*other, 100, 3);
  EXPECT_EQ(Rows(*writer), 8);
  EXPECT_EQ(First(*writer, "PRAGMA integrity_check"), "ok");
  InsertRows(*writer, 200, 2);  // the writer goes on after its rollback
  EXPECT_EQ(Rows(*other), 10);
  other.reset();
  writer.reset();

  auto reopened = MustOpen(path, nullptr);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(First(*reopened, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Rows(*reopened), 10);
  auto others = reopened->QueryInt("SELECT count(*) FROM t WHERE id BETWEEN 100 AND 102");
  ASSERT_TRUE(others.ok());
  EXPECT_EQ(*others, 3);
}

// After a checkpoint (PASSIVE or RESTART) the next commit restarts the WAL from its start with a
// new salt, over the frames of a longer old WAL that stay behind it; recovery from that file
// (reopened without a checkpoint) finds exactly the new commits.
class WalWriteBufferRestartTest : public ::testing::TestWithParam<const char*> {};

TEST_P(WalWriteBufferRestartTest, RestartedWalOverALongerOneRecovers) {
  testing::TempDir dir;
  const std::string path = dir.File("restart.db");
  auto writer = OpenWalWriter(path, "NORMAL");
  ASSERT_NE(writer, nullptr);
  auto reader = MustOpen(path, nullptr);
  ASSERT_NE(reader, nullptr);
  int rows = 0;
  for (int k = 0; k < 5; ++k, rows += 40) InsertRows(*writer, rows, 40);
  const std::string old_wal = testing::ReadFile(path + "-wal");
  ASSERT_GT(old_wal.size(), std::size_t{150} * 4120);

  auto checkpoint = writer->QueryTexts(std::string("PRAGMA wal_checkpoint(") + GetParam() + ")");
  ASSERT_TRUE(checkpoint.ok()) << checkpoint.status().ToString();
  ASSERT_EQ(checkpoint->front(), "0") << "checkpoint busy";
  for (int k = 0; k < 3; ++k, rows += 5) {
    InsertRows(*writer, 1000 + 10 * k, 5);
    EXPECT_EQ(Rows(*reader), rows + 5);
  }
  const std::string new_wal = testing::ReadFile(path + "-wal");
  EXPECT_EQ(new_wal.size(), old_wal.size()) << "the old frames stay behind the new ones";
  EXPECT_NE(new_wal.substr(16, 8), old_wal.substr(16, 8)) << "no new salt: the WAL did not restart";
  EXPECT_EQ(First(*reader, "PRAGMA integrity_check"), "ok");

  reader.reset();
  CloseKeepingWal(writer);
  auto reopened = MustOpen(path, nullptr);  // first connection: rebuilds the wal-index
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(First(*reopened, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Rows(*reopened), rows);
  auto newest = reopened->QueryInt("SELECT count(*) FROM t WHERE id >= 1000");
  ASSERT_TRUE(newest.ok());
  EXPECT_EQ(*newest, 15);
}

INSTANTIATE_TEST_SUITE_P(Checkpoint, WalWriteBufferRestartTest,
                         ::testing::Values("PASSIVE", "RESTART"));

// Without SQLITE_IOCAP_POWERSAFE_OVERWRITE (URI psow=0) SQLite pads each commit to a sector and
// syncs inside it: the shim buffers nothing, every SQLite write is one file write.
TEST(WalWriteBufferPsowTest, WithoutPowersafeOverwriteEveryWriteGoesThrough) {
  testing::TempDir dir;
  const std::string path = dir.File("psow.db");
  auto writer = OpenWalWriter("file:" + path + "?psow=0", "FULL");
  ASSERT_NE(writer, nullptr);
  auto reader = MustOpen(path, nullptr);
  ASSERT_NE(reader, nullptr);
  int rows = 0;
  for (int k = 0; k < 3; ++k, rows += 40) {
    const WalWriteBufferCounters before = WalWriteBufferStats();
    InsertRows(*writer, rows, 40);
    const WalWriteBufferCounters after = WalWriteBufferStats();
    EXPECT_GE(after.sqlite_writes - before.sqlite_writes, 80);
    EXPECT_EQ(after.file_writes - before.file_writes, after.sqlite_writes - before.sqlite_writes);
    EXPECT_EQ(Rows(*reader), rows + 40);
  }
  reader.reset();
  CloseKeepingWal(writer);
  auto reopened = MustOpen(path, nullptr);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(First(*reopened, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Rows(*reopened), rows);
}

}  // namespace
}  // namespace bblib
