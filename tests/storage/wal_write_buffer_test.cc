// The WAL write buffer (storage/wal_write_buffer.h): a writer through the shim makes one file
// write per 64 KiB of a committed transaction instead of two per frame, and every commit is in the file
// the moment it is committed, for a connection that does not use the shim (the server's
// readers): with synchronous NORMAL (no sync at commit), across a rolled-back savepoint, a
// transaction larger than the buffer, and a checkpoint that resets the WAL. The file is
// intact afterwards (integrity_check, every row after close and reopen).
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
  const char* vfs = WalWriteBufferVfs();
  ASSERT_NE(vfs, nullptr);
  testing::TempDir dir;
  const std::string path = dir.File("wal.db");
  auto writer = MustOpen(path, vfs);
  ASSERT_NE(writer, nullptr);
  ASSERT_EQ(First(*writer, "PRAGMA journal_mode = WAL"), "wal");
  ASSERT_TRUE(writer->Exec(std::string("PRAGMA synchronous = ") + GetParam()).ok());
  ASSERT_TRUE(writer->Exec("PRAGMA wal_autocheckpoint = 0").ok());
  ASSERT_TRUE(writer->Exec("CREATE TABLE t (id INTEGER PRIMARY KEY, body BLOB)").ok());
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
  // before the commit) and a commit after it.
  ASSERT_TRUE(writer->Exec("PRAGMA cache_size = 100").ok());
  InsertRows(*writer, 2000, 2500);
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
  ASSERT_TRUE(writer->Exec("PRAGMA wal_autocheckpoint = 0").ok());
  writer.reset();
  auto reopened = MustOpen(path, nullptr);
  ASSERT_NE(reopened, nullptr);
  EXPECT_EQ(Rows(*reopened), rows);
  EXPECT_EQ(First(*reopened, "PRAGMA integrity_check"), "ok");
}

INSTANTIATE_TEST_SUITE_P(Sync, WalWriteBufferTest, ::testing::Values("FULL", "NORMAL"));

}  // namespace
}  // namespace bblib
