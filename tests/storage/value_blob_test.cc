// The value BLOBs of schema versions 2 and 3 (experience_values.h): a corrupt BLOB is
// reported naming its experience or evaluation row and changes nothing, and BLOBs shorter
// than a grown schema read as not given. Real files, closed and reopened.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {


void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

TEST(ValueBlobTest, ACorruptBlobIsReportedNamingItsExperience) {
  TempDir dir;
  std::string path = dir.File("corrupt.db");
  {
    auto store = MustOpen(path);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(3, 20, "x-", "keep")).ok());
    ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(4, 20, "y-", "op")).ok());
  }
  // Forget("op") recomputes evaluations the kept experiences share: their BLOBs are read.
  RawExec(path, "UPDATE experiences SET state = x'0102030405' WHERE experience_id = 'x-3'");
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto content = store->Read("hexapod");
  ASSERT_FALSE(content.ok());
  EXPECT_EQ(content.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(content.status().message().find("experience 'x-3' (origin " + store->uuid() +
                                            "): state values are corrupt: 5 bytes"),
            std::string::npos)
      << content.status().message();
  store.reset();
  RawExec(path, "UPDATE experiences SET performance = zeroblob(16 * 20) WHERE source = 'keep'");
  store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto before = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(before.ok());
  auto forget = store->Forget("hexapod", "op");
  ASSERT_FALSE(forget.ok());
  EXPECT_EQ(forget.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(forget.status().message().find(": experience 'x-"), std::string::npos)
      << forget.status().message();
  EXPECT_NE(forget.status().message().find("performance values are corrupt: 320 bytes"),
            std::string::npos)
      << forget.status().message();
  // Forget changed nothing.
  auto after = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(after.ok());
  ASSERT_EQ(after->size(), before->size());
  for (std::size_t i = 0; i < before->size(); ++i) {
    EXPECT_EQ((*after)[i].configuration, (*before)[i].configuration);
    EXPECT_EQ((*after)[i].context.bins, (*before)[i].context.bins);
    EXPECT_EQ((*after)[i].stats, (*before)[i].stats);
  }
  EXPECT_EQ(store->Count("hexapod")->experiences, 40);
  // A corrupt evaluation row is named too.
  store.reset();
  RawExec(path, "UPDATE evaluations SET stats = x'00' WHERE id = (SELECT min(id) FROM "
                "evaluations)");
  store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto listed = store->ListEvaluations("hexapod", {});
  ASSERT_FALSE(listed.ok());
  EXPECT_EQ(listed.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(listed.status().message().find(": evaluation row 1: statistics values are corrupt: "
                                           "1 bytes, expected a multiple of 40 up to 400"),
            std::string::npos)
      << listed.status().message();
}

TEST(ValueBlobTest, ValuesOfFeaturesAddedLaterAreNotGiven) {
  TempDir dir;
  std::string path = dir.File("grown.db");
  std::vector<Experience> old = RandomExperiences(5, 10, "o-", "op");
  {
    auto store = MustOpen(path);
    Populate(*store);
    ASSERT_TRUE(store->RecordExperiences("hexapod", old).ok());
    ASSERT_TRUE(store->AddStateFeature("hexapod", {"wind", "m/s", 0, 20, 5, 1, {}}).ok());
    PerformanceFeature noise{"noise", "dB", 0, 100, PerformanceKind::kAction, Optimum::kNone, {}};
    Status added = store->AddPerformanceFeature("hexapod", noise);
    ASSERT_TRUE(added.ok()) << added.ToString();
  }
  auto store = MustOpen(path);
  ASSERT_NE(store, nullptr);
  auto schema = store->GetCaseBase("hexapod");
  ASSERT_TRUE(schema.ok());
  auto content = store->Read("hexapod");
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  for (const Experience& e : content->casebases.at(0).experiences) {
    ASSERT_EQ(e.state.size(), schema->state.size());
    ASSERT_EQ(e.performance.size(), schema->performance.size());
    EXPECT_TRUE(std::isnan(e.state.back()));
    EXPECT_TRUE(std::isnan(e.performance.back().mean));
    EXPECT_TRUE(std::isnan(e.performance.back().std));
  }
  // New experiences carry the new features; Forget folds old and new rows alike.
  Experience grown = RandomExperiences(6, 1, "n-", "other")[0];
  grown.state.push_back(7.5);
  grown.performance.push_back({42.0, 1.5});
  ASSERT_TRUE(store->RecordExperiences("hexapod", {grown}).ok());
  auto forget = store->Forget("hexapod", "op");
  ASSERT_TRUE(forget.ok()) << forget.status().ToString();
  auto left = store->Read("hexapod");
  ASSERT_TRUE(left.ok());
  ASSERT_EQ(left->casebases.at(0).experiences.size(), 1u);
  grown.origin = store->uuid();
  grown.committed_at_ms = left->casebases.at(0).experiences[0].committed_at_ms;
  ExpectSameExperience(grown, left->casebases.at(0).experiences[0]);
}

}  // namespace
}  // namespace bblib::testing
