// Change tracking of a shared PostgreSQL library (store.h: ChangeCounter, synced_changes,
// MarkSynced), what a server's follower relies on: a batch whose ops only read counts nothing
// (so servers catching up do not wake each other), a write counts once however many of a
// batch's ops write and whichever of them rolled back, and a store stays in sync through its
// own commits until another process commits in between. Skipped, saying why, without a server.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "tests/storage/store_fixtures.h"

namespace bblib::testing {
namespace {

class PgChangeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (PostgresTestUrl().empty()) {
      GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST "
                      "(./scripts/test runs the suite inside pg_virtualenv)";
    }
  }
  std::int64_t Counter(Store& store) {
    auto counter = store.ChangeCounter();
    EXPECT_TRUE(counter.ok()) << counter.status().ToString();
    return counter.ok() ? *counter : -1;
  }
  LibraryPlace place_{Backend::kPostgres};
};

using Ops = std::vector<std::function<Status(Store&)>>;

TEST_F(PgChangeTest, ABatchThatOnlyReadsCountsNothing) {
  auto store = MustOpen(place_.Location("lib"));
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(store->shared());
  Populate(*store);
  std::int64_t before = Counter(*store);
  EXPECT_EQ(store->synced_changes(), before);
  auto batch = store->WriteBatch(Ops{
      [](Store& s) { return s.ListConfigurations("hexapod").status(); },
      [](Store& s) { return s.Count("hexapod").status(); },
      [](Store&) { return Status::Ok(); },
  });
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  for (const Status& op : *batch) EXPECT_TRUE(op.ok()) << op.ToString();
  EXPECT_EQ(Counter(*store), before);
  EXPECT_EQ(store->synced_changes(), before);
}

TEST_F(PgChangeTest, ABatchCountsOnceEvenWhenTheOpThatTookTheWriterRowRolledBack) {
  auto store = MustOpen(place_.Location("lib"));
  ASSERT_NE(store, nullptr);
  Populate(*store);
  auto experiences = RandomExperiences(3, 10, "e", "op1");
  std::int64_t before = Counter(*store);
  auto batch = store->WriteBatch(Ops{
      // Writes (takes the writer row), then fails: its savepoint is rolled back.
      [](Store& s) {
        Status put =
            s.PutBehavior("hexapod", ParameterBehavior("x1", 7), NamePolicy::kConflict).status();
        return put.ok() ? Conflict("rolled back on purpose") : put;
      },
      [](Store& s) { return s.Count("hexapod").status(); },
      [&](Store& s) { return s.RecordExperiences("hexapod", experiences).status(); },
      [](Store& s) {
        return s.PutBehavior("hexapod", ParameterBehavior("x2", 8), NamePolicy::kConflict).status();
      },
  });
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_EQ((*batch)[0].code(), StatusCode::kConflict);
  for (std::size_t i = 1; i < batch->size(); ++i) EXPECT_TRUE((*batch)[i].ok()) << i;
  EXPECT_EQ(Counter(*store), before + 1);
  EXPECT_EQ(store->synced_changes(), before + 1);
  EXPECT_EQ(store->Count("hexapod")->experiences, 10);
  EXPECT_EQ(store->GetBehavior("hexapod", "x1").status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(store->GetBehavior("hexapod", "x2").ok());
  // A batch whose only writing op fails counts nothing at all.
  auto failed = store->WriteBatch(Ops{[](Store& s) {
    return s.PutBehavior("hexapod", ParameterBehavior("x2", 9), NamePolicy::kConflict).status();
  }});
  ASSERT_TRUE(failed.ok());
  EXPECT_EQ((*failed)[0].code(), StatusCode::kConflict);
  EXPECT_EQ(Counter(*store), before + 1);
}

TEST_F(PgChangeTest, AStoreIsInSyncThroughItsOwnCommitsUntilAnotherCommitsInBetween) {
  auto mine = MustOpen(place_.Location("lib"));
  ASSERT_NE(mine, nullptr);
  Populate(*mine);
  auto theirs = MustOpen(place_.Location("lib"));
  ASSERT_NE(theirs, nullptr);
  std::int64_t start = Counter(*mine);
  EXPECT_EQ(mine->synced_changes(), start);    // Populate: its own commits, one after another
  EXPECT_EQ(theirs->synced_changes(), start);  // opened after them
  auto experiences = RandomExperiences(4, 30, "e", "op1");
  ASSERT_TRUE(
      mine->RecordExperiences("hexapod", {experiences.begin(), experiences.begin() + 10}).ok());
  EXPECT_EQ(mine->synced_changes(), start + 1);
  // Another store commits: mine does not know what it wrote, and stays behind after its next
  // own commit too; the other store was behind already (it did not see mine).
  ASSERT_TRUE(
      theirs->RecordExperiences("hexapod", {experiences.begin() + 10, experiences.begin() + 20})
          .ok());
  EXPECT_EQ(theirs->synced_changes(), start);
  ASSERT_TRUE(
      mine->RecordExperiences("hexapod", {experiences.begin() + 20, experiences.end()}).ok());
  EXPECT_EQ(mine->synced_changes(), start + 1);
  EXPECT_EQ(Counter(*mine), start + 3);
  // After re-reading the library (a rebuild), the owner marks the counter it read first.
  mine->MarkSynced(start + 3);
  ASSERT_TRUE(mine->PutBehavior("hexapod", ParameterBehavior("x", 3), NamePolicy::kConflict).ok());
  EXPECT_EQ(mine->synced_changes(), start + 4);
  // Reads never count.
  ASSERT_TRUE(mine->Read("").ok());
  ASSERT_TRUE(theirs->ListEvaluations("hexapod", {}).ok());
  EXPECT_EQ(Counter(*theirs), start + 4);
}

TEST(SqliteChangeTest, AnSqliteLibraryIsNotSharedAndAlwaysInSync) {
  TempDir dir;
  auto store = MustOpen(dir.File("lib.db"));
  ASSERT_NE(store, nullptr);
  Populate(*store);
  EXPECT_FALSE(store->shared());
  EXPECT_EQ(*store->ChangeCounter(), 0);
  EXPECT_EQ(store->synced_changes(), 0);
}

}  // namespace
}  // namespace bblib::testing
