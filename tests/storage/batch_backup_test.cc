// WriteBatch (one transaction, one savepoint per op) and Backup while another connection writes.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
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

// Group-commit operations touching the same evaluations, one of them rolled back after it
// pooled an experience into them: the stored statistics equal a library that never saw the
// failing op (a store caching evaluation rows across the batch must drop them on rollback),
// both within the same batch and in the batch after it.
TEST_P(WriteBatchTest, ARolledBackOpLeavesTheEvaluationsOfTheOthersExact) {
  auto first = RandomExperiences(91, 12, "a", "op1");
  auto second = RandomExperiences(92, 12, "b", "op1");
  auto third = RandomExperiences(93, 12, "c", "op1");
  Experience conflicting = first[3];
  conflicting.performance[0].mean += 1;
  auto reference = MustOpen(Location("reference.db"));
  Populate(*reference);
  for (const auto* experiences : {&first, &second, &third}) {
    for (const Experience& e : *experiences) {
      ASSERT_TRUE(reference->RecordExperiences("hexapod", {e}).ok());
    }
  }
  std::string path = Location("lib.db");
  {
    auto store = MustOpen(path);
    Populate(*store);
    std::vector<std::function<Status(Store&)>> ops;
    for (const auto* experiences : {&first, &second}) {
      for (std::size_t i = 0; i < experiences->size(); ++i) {
        const Experience& e = (*experiences)[i];
        ops.push_back([&e](Store& s) { return s.RecordExperiences("hexapod", {e}).status(); });
        if (experiences == &second && i == 5) {
          // Pools third[0] into its evaluation, then conflicts: all of it rolls back.
          ops.push_back([&](Store& s) {
            return s.RecordExperiences("hexapod", {third[0], conflicting}).status();
          });
        }
      }
    }
    auto results = store->WriteBatch(ops);
    ASSERT_TRUE(results.ok()) << results.status().ToString();
    for (std::size_t i = 0; i < results->size(); ++i) {
      EXPECT_EQ((*results)[i].code(), i == 18 ? StatusCode::kConflict : StatusCode::kOk) << i;
    }
    std::vector<std::function<Status(Store&)>> next;
    for (const Experience& e : third) {
      next.push_back([&e](Store& s) { return s.RecordExperiences("hexapod", {e}).status(); });
    }
    auto later = store->WriteBatch(next);
    ASSERT_TRUE(later.ok()) << later.status().ToString();
    for (const Status& status : *later) EXPECT_TRUE(status.ok()) << status.ToString();
  }
  auto store = MustOpen(path);
  auto got = store->ListEvaluations("hexapod", {});
  auto want = reference->ListEvaluations("hexapod", {});
  ASSERT_TRUE(got.ok() && want.ok());
  ASSERT_EQ(got->size(), want->size());
  std::map<std::string, EvaluationStats> by_key;
  for (const auto& r : *want) by_key[r.configuration + "|" + r.setup + "|" + r.context.Key(
                                         ReferenceHexapodSchema())] = r.stats;
  for (const auto& r : *got) {
    std::string key = r.configuration + "|" + r.setup + "|" + r.context.Key(ReferenceHexapodSchema());
    ASSERT_TRUE(by_key.count(key)) << key;
    EXPECT_TRUE(by_key[key] == r.stats) << key;  // exactly: the same fold order
  }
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

// The checkpoint moves every frame into the main file and keeps the WAL file, which the next
// commits write over from its start instead of appending (sqlite_store.cc, WalSizeLimit).
TEST(CheckpointTest, MovesTheWalIntoTheFileAndTheNextCommitsWriteOverIt) {
  TempDir dir;
  std::string path = dir.File("lib.db");
  auto store = MustOpen(path);
  Populate(*store);
  ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(95, 100, "e", "op1")).ok());
  const auto wal_size = std::filesystem::file_size(path + "-wal");
  ASSERT_GT(wal_size, 0u);
  std::string before = Dump(*store);
  auto first = store->Count("hexapod");
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(store->Checkpoint().ok());
  // Everything is in the main file: a reader of the main file alone (the WAL copied away
  // would be needed otherwise) sees it all.
  {
    TempDir copy;
    std::filesystem::copy_file(path, copy.File("lib.db"));
    OpenOptions read_only;
    read_only.read_only = true;
    auto alone = OpenStore(copy.File("lib.db"), read_only);
    ASSERT_TRUE(alone.ok()) << alone.status().ToString();
    EXPECT_EQ(Dump(**alone), before);
  }
  EXPECT_EQ(std::filesystem::file_size(path + "-wal"), wal_size);  // kept, not emptied
  EXPECT_EQ(Dump(*store), before);
  // Smaller commits than the first: written over the start of the file, which does not grow.
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(store
                    ->RecordExperiences("hexapod", RandomExperiences(96 + i, 10,
                                                                     "r" + std::to_string(i),
                                                                     "op1"))
                    .ok());
    EXPECT_EQ(std::filesystem::file_size(path + "-wal"), wal_size) << i;
  }
  store.reset();
  auto reopened = MustOpen(path);
  auto counts = reopened->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, first->experiences + 30);
  store = std::move(reopened);
  auto inside = store->WriteBatch({[](Store& s) { return s.Checkpoint(); }});
  ASSERT_TRUE(inside.ok());
  EXPECT_EQ((*inside)[0].code(), StatusCode::kFailedPrecondition);
}

BBLIB_STORE_TEST_SUITE(WriteBatchTest);
BBLIB_STORE_TEST_SUITE(BackupTest);

}  // namespace
}  // namespace bblib::testing
