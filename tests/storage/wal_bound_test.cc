// The WAL of a writing SqliteStore under continuous writes with no idle checkpoint: commits do
// not checkpoint at SQLite's default 1 000 pages (the server's idle checkpoint does that work),
// yet a checkpoint still runs inside a commit once the WAL passes 16 384 pages
// (sqlite_store.cc, kWalAutocheckpointPages), so the file stays bounded; everything written is
// there after close and reopen. A WAL that a reader let grow past the bound is cut back to it
// (PRAGMA journal_size_limit) once the reader is gone and the WAL restarts. With a background
// checkpointer (the server's), the same bound holds while the commits go on, and the WAL is
// written over from its start after each round.
#include <sqlite3.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "storage/sqlite_store.h"
#include "tests/storage/store_fixtures.h"

namespace bblib {
namespace {

// The checkpoint sequence number in a WAL file's header (bytes 12-15, big-endian; SQLite's WAL
// format): it changes each time the WAL restarts from its beginning.
std::uint32_t WalSequence(const std::string& wal) {
  unsigned char header[16] = {};
  std::FILE* file = std::fopen(wal.c_str(), "rb");
  if (file == nullptr) return 0;
  const std::size_t got = std::fread(header, 1, sizeof(header), file);
  std::fclose(file);
  if (got != sizeof(header)) return 0;
  return (std::uint32_t{header[12]} << 24) | (std::uint32_t{header[13]} << 16) |
         (std::uint32_t{header[14]} << 8) | std::uint32_t{header[15]};
}

std::int64_t FileSize(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 ? static_cast<std::int64_t>(info.st_size) : 0;
}

// Everything written is there after close and reopen.
void ExpectExperiencesAfterReopen(const std::string& path, std::int64_t expected) {
  auto reopened = testing::MustOpen(path);
  ASSERT_NE(reopened, nullptr);
  auto counts = reopened->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, expected);
}

TEST(WalBoundTest, CommitsCheckpointOnlyPastTheBoundAndTheWalStaysBounded) {
  testing::TempDir dir;
  const std::string path = dir.File("library.db");
  constexpr std::int64_t kBoundPages = 16384;
  // The page size of new libraries + the WAL frame header (SQLite WAL format).
  constexpr std::int64_t kFrame = OpenOptions::kNewLibraryPageSize + 24;
  std::int64_t largest = 0;         // the -wal file's largest size seen after a commit
  std::int64_t largest_commit = 0;  // the most one commit grew it
  int reused = 0;                   // commits after the first that did not grow it (reset WAL)
  int batches = 0;
  {
    auto store = testing::MustOpen(path);
    ASSERT_NE(store, nullptr);
    testing::Populate(*store);
    // Until a checkpoint reset the WAL and several commits wrote into the reused file.
    for (; batches < 400 && reused < 5; ++batches) {
      auto experiences = testing::RandomExperiences(static_cast<std::uint64_t>(batches), 500,
                                                    "b" + std::to_string(batches) + "-", "wal");
      std::int64_t before = FileSize(path + "-wal");
      auto report = store->RecordExperiences("hexapod", experiences);
      ASSERT_TRUE(report.ok()) << report.status().ToString();
      ASSERT_EQ(report->stored, 500);
      std::int64_t after = FileSize(path + "-wal");
      largest_commit = std::max(largest_commit, after - before);
      if (before > 0 && after <= before) ++reused;
      largest = std::max(largest, after);
    }
  }
  ASSERT_EQ(reused, 5) << "no checkpoint reset the WAL in " << batches << " commits";
  // Past SQLite's default: commits under load did not checkpoint at 1 000 pages.
  EXPECT_GT(largest, 2000 * kFrame);
  // Bounded: a commit checkpoints once the WAL passed the bound, so the file holds at most the
  // bound plus one commit's frames (and the 32-byte header).
  EXPECT_LE(largest, kBoundPages * kFrame + largest_commit + 32);
  auto reopened = testing::MustOpen(path);
  ASSERT_NE(reopened, nullptr);
  auto counts = reopened->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_GT(counts->experiences, 0);
  EXPECT_EQ(counts->experiences, 500 * batches);
}

// A reader that holds one read transaction keeps every frame written after it started: no
// checkpoint may reset the WAL, which grows past the bound. Once the reader is gone, the idle
// checkpoint (RESTART) moves everything into the database and the next commit starts the WAL
// over; journal_size_limit then cuts the file back to the bound. Without that pragma the file
// keeps the size the reader let it reach.
TEST(WalBoundTest, AWalThatAReaderLetGrowIsCutBackToTheBound) {
  testing::TempDir dir;
  const std::string path = dir.File("library.db");
  constexpr std::int64_t kPage = OpenOptions::kNewLibraryPageSize;
  constexpr std::int64_t kBound = 32 + 16384 * (kPage + 24);  // WalSizeLimit in sqlite_store.cc
  constexpr int kPerBatch = 500;
  auto store = testing::MustOpen(path);
  ASSERT_NE(store, nullptr);
  testing::Populate(*store);
  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &reader, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(reader, "BEGIN; SELECT count(*) FROM experiences;", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  int batches = 0;
  auto write_batch = [&] {
    auto experiences = testing::RandomExperiences(static_cast<std::uint64_t>(batches),
                                                  kPerBatch, "g" + std::to_string(batches) + "-",
                                                  "wal");
    ++batches;
    auto report = store->RecordExperiences("hexapod", experiences);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    ASSERT_EQ(report->stored, kPerBatch);
  };
  while (FileSize(path + "-wal") < kBound + kBound / 4 && batches < 2000) write_batch();
  const std::int64_t grown = FileSize(path + "-wal");
  ASSERT_GE(grown, kBound + kBound / 4) << "the reader did not pin the WAL";
  ASSERT_EQ(sqlite3_exec(reader, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_close(reader), SQLITE_OK);

  ASSERT_TRUE(store->Checkpoint().ok());
  write_batch();  // restarts the WAL at its beginning: the file is cut to the bound
  EXPECT_LE(FileSize(path + "-wal"), kBound) << "grown to " << grown;
  EXPECT_GT(FileSize(path + "-wal"), 0);  // kept for reuse, not deleted
  store.reset();
  ExpectExperiencesAfterReopen(path, static_cast<std::int64_t>(kPerBatch) * batches);
}

// The server's mode: checkpoints run on the WalCheckpointer's thread, the writer only copies
// the last few frames of each round. Under continuous commits the WAL still restarts (is
// written over from its start) again and again and stays within a few bounds, the thread did
// the passes, nothing failed, and everything is there after close and reopen.
TEST(WalBoundTest, ABackgroundCheckpointerKeepsTheWalBoundedWhileCommitsGoOn) {
  testing::TempDir dir;
  const std::string path = dir.File("library.db");
  constexpr int kBound = 512;  // frames: 1 MiB at 2 KiB pages
  constexpr std::int64_t kFrame = OpenOptions::kNewLibraryPageSize + 24;
  constexpr int kPerBatch = 50;
  OpenOptions options;
  options.background_checkpoint = true;
  options.wal_bound_frames = kBound;
  auto store = testing::MustOpen(path, options);
  ASSERT_NE(store, nullptr);
  testing::Populate(*store);
  const auto* sqlite = dynamic_cast<const SqliteStore*>(store.get());
  ASSERT_NE(sqlite, nullptr);
  ASSERT_NE(sqlite->checkpointer(), nullptr);
  std::int64_t largest = 0;
  int restarts = 0;  // the WAL header's checkpoint sequence number moved: written over anew
  int batches = 0;
  std::uint32_t sequence = WalSequence(path + "-wal");
  for (; batches < 2000 && restarts < 8; ++batches) {
    auto experiences = testing::RandomExperiences(static_cast<std::uint64_t>(batches), kPerBatch,
                                                  "k" + std::to_string(batches) + "-", "wal");
    auto report = store->RecordExperiences("hexapod", experiences);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    ASSERT_EQ(report->stored, kPerBatch);
    largest = std::max(largest, FileSize(path + "-wal"));
    const std::uint32_t now = WalSequence(path + "-wal");
    if (now != sequence) ++restarts;
    sequence = now;
  }
  ASSERT_EQ(restarts, 8) << "the WAL did not restart in " << batches << " commits";
  EXPECT_GT(sqlite->checkpointer()->passes(), 0u);
  EXPECT_GT(sqlite->checkpointer()->finishes(), 0u);
  EXPECT_EQ(sqlite->checkpointer()->failures(), 0u);
  // The thread copies while the writer commits, so the WAL passes the bound by what is
  // committed during a round (journal_size_limit cuts it back at each restart).
  EXPECT_LE(largest, 8 * kBound * kFrame) << "after " << batches << " commits";
  RecordProperty("commits", batches);
  RecordProperty("largest_wal_frames", static_cast<int>(largest / kFrame));
  RecordProperty("passes", static_cast<int>(sqlite->checkpointer()->passes()));
  RecordProperty("finishes", static_cast<int>(sqlite->checkpointer()->finishes()));
  store.reset();
  ExpectExperiencesAfterReopen(path, static_cast<std::int64_t>(kPerBatch) * batches);
}

}  // namespace
}  // namespace bblib
