// WriteBatch (one transaction, one savepoint per op) and Backup while another connection writes.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

class WriteBatchTest : public StoreTest {};
class BackupTest : public StoreTest {};

TEST_P(WriteBatchTest, AFailingOpInTheMiddleIsRolledBackAlone) {
  std::string path = Location("lib.db");
  auto first = RandomExperiences(81, 10, "a", "op1");
  auto second = RandomExperiences(82, 10, "b", "op1");
  {
    auto store = MustOpen(path);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", {first[0]}).ok());
    Experience conflicting = first[0];
    conflicting.performance[1].mean += 2;
    std::vector<std::function<Status(Store&)>> ops = {
        [&](Store& s) { return s.RecordExperiences("hexapod", first).status(); },
        [&](Store& s) {
          // Writes something, then fails: the op's savepoint drops its write too.
          Status put = s.PutBehavior("hexapod", ParameterBehavior("half", 5), NamePolicy::kConflict)
                           .status();
          if (!put.ok()) return put;
          return s.RecordExperiences("hexapod", {second[0], conflicting}).status();
        },
        [&](Store& s) { return s.RecordExperiences("hexapod", second).status(); },
    };
    auto results = store->WriteBatch(ops);
    ASSERT_TRUE(results.ok()) << results.status().ToString();
    ASSERT_EQ(results->size(), 3u);
    EXPECT_TRUE((*results)[0].ok());
    EXPECT_EQ((*results)[1].code(), StatusCode::kConflict);
    EXPECT_EQ((*results)[1].message(),
              "experience_id 'a0' (index 1) is already stored with other content");
    EXPECT_TRUE((*results)[2].ok()) << (*results)[2].ToString();
  }
  auto store = MustOpen(path);  // committed together
  auto counts = store->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, 20);
  EXPECT_EQ(store->GetBehavior("hexapod", "half").status().code(), StatusCode::kNotFound);
  // A batch on a read-only store is refused.
  store.reset();
  OpenOptions read_only;
  read_only.read_only = true;
  store = MustOpen(path, read_only);
  auto refused = store->WriteBatch({[](Store&) { return Status::Ok(); }});
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
}

TEST_P(BackupTest, ACopyMadeWhileAnotherConnectionWritesIsConsistent) {
  std::string path = Location("lib.db");
  auto writer = MustOpen(path);
  Populate(*writer);
  ASSERT_TRUE(writer->RecordExperiences("hexapod", RandomExperiences(90, 200, "s", "op1")).ok());
  std::atomic<bool> stop{false};
  std::atomic<int> batches{0};
  std::thread thread([&] {
    for (int i = 0; !stop && i < 2000; ++i) {
      auto batch = RandomExperiences(100 + i, 20, "w" + std::to_string(i) + "-", "op2");
      if (!writer->RecordExperiences("hexapod", batch).ok()) return;
      ++batches;
    }
  });
  while (batches < 3) std::this_thread::yield();
  auto reader = MustOpen(path);
  std::string copy = File("copy.db");
  Status status = reader->Backup(copy);
  int written_before_end = batches;
  stop = true;
  thread.join();
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_FALSE(std::filesystem::exists(copy + ".tmp"));
  OpenOptions read_only;
  read_only.read_only = true;  // runs quick_check
  auto backup = MustOpen(copy, read_only);
  EXPECT_EQ(backup->uuid(), writer->uuid());
  auto counts = backup->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_GE(counts->experiences, 200 + 20 * 3);
  EXPECT_LE(counts->experiences, 200 + 20 * written_before_end + 20);
  EXPECT_EQ(counts->experiences % 20, 0);  // whole batches only
  // Evaluations in the copy agree with its experiences.
  auto evaluations = backup->ListEvaluations("hexapod", {});
  std::int64_t n = 0;
  for (const auto& e : *evaluations) n += e.stats.n;
  EXPECT_EQ(n, counts->experiences);
}

TEST(CheckpointTest, EmptiesTheWalAndKeepsEverything) {
  TempDir dir;
  std::string path = dir.File("lib.db");
  auto store = MustOpen(path);
  Populate(*store);
  ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(95, 100, "e", "op1")).ok());
  ASSERT_GT(std::filesystem::file_size(path + "-wal"), 0u);
  std::string before = Dump(*store);
  ASSERT_TRUE(store->Checkpoint().ok());
  EXPECT_EQ(std::filesystem::file_size(path + "-wal"), 0u);
  EXPECT_EQ(Dump(*store), before);
  auto inside = store->WriteBatch({[](Store& s) { return s.Checkpoint(); }});
  ASSERT_TRUE(inside.ok());
  EXPECT_EQ((*inside)[0].code(), StatusCode::kFailedPrecondition);
}

BBLIB_STORE_TEST_SUITE(WriteBatchTest);
BBLIB_STORE_TEST_SUITE(BackupTest);

}  // namespace
}  // namespace bblib::testing
