// Recording experiences: incremental statistics against a two-pass reference, duplicates and
// conflicts, all-or-nothing batches, origin and commit time, schema growth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "storage/sqlite_store.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

class RecordTest : public StoreTest {};

void ExpectClose(double actual, double expected, const std::string& what) {
  EXPECT_NEAR(actual, expected, 1e-9 * std::max(1.0, std::fabs(expected))) << what;
}

TEST_P(RecordTest, IncrementalStatisticsEqualATwoPassReference) {
  std::string path = Location("lib.db");
  Schema schema = ReferenceHexapodSchema();
  auto experiences = RandomExperiences(11, 400, "e", "op1");
  {
    auto store = MustOpen(path);
    Populate(*store);
    std::set<std::string> touched;
    for (int batch = 0; batch < 4; ++batch) {
      std::vector<Experience> part(experiences.begin() + batch * 100,
                                   experiences.begin() + (batch + 1) * 100);
      auto report = store->RecordExperiences("hexapod", part);
      ASSERT_TRUE(report.ok()) << report.status().ToString();
      EXPECT_EQ(report->stored, 100);
      EXPECT_EQ(report->duplicates, 0);
      std::set<std::string> once;
      for (const auto& r : report->evaluations) {
        EXPECT_TRUE(once.insert(EvaluationKeyOf(schema, r)).second) << "listed twice";
      }
    }
  }
  auto store = MustOpen(path);  // reopened: the statistics were stored, not just computed
  auto reference = TwoPass(schema, experiences);
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  ASSERT_EQ(evaluations->size(), reference.size());
  for (const auto& record : *evaluations) {
    std::string key = EvaluationKeyOf(schema, record);
    ASSERT_EQ(reference.count(key), 1u) << key;
    const ReferenceStats& r = reference[key];
    EXPECT_EQ(record.stats.n, r.n);
    EXPECT_EQ(record.stats.failures, r.failures);
    ASSERT_EQ(record.stats.features.size(), schema.performance.size());
    for (std::size_t i = 0; i < schema.performance.size(); ++i) {
      const FeatureStats& f = record.stats.features[i];
      EXPECT_EQ(f.count, r.count[i]);
      EXPECT_EQ(f.cycle_count, r.cycle_count[i]);
      ExpectClose(f.mean, r.mean[i], key + " mean");
      ExpectClose(f.m2, r.m2[i], key + " m2");
      ExpectClose(f.cycle_mean, r.cycle_mean[i], key + " cycle");
    }
  }
  auto counts = store->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, 400);
  std::int64_t failures = 0;
  for (const auto& e : experiences) failures += e.outcome == Outcome::kFailure;
  EXPECT_EQ(counts->failures, failures);
}

TEST_P(RecordTest, ExperiencesGetTheLibraryOriginAndTheirCommitTime) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  std::int64_t before = NowMs();
  ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(3, 5, "e", "op1")).ok());
  std::int64_t after = NowMs();
  auto content = store->Read("hexapod");
  ASSERT_TRUE(content.ok());
  ASSERT_EQ(content->casebases[0].experiences.size(), 5u);
  for (const auto& e : content->casebases[0].experiences) {
    EXPECT_EQ(e.origin, store->uuid());
    EXPECT_GE(e.committed_at_ms, before);
    EXPECT_LE(e.committed_at_ms, after);
  }
}

TEST_P(RecordTest, AKnownIdWithTheSameContentIsADuplicate) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  auto experiences = RandomExperiences(4, 20, "e", "op1");
  ASSERT_TRUE(store->RecordExperiences("hexapod", experiences).ok());
  std::string before = Dump(*store);
  auto again = store->RecordExperiences("hexapod", experiences);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->stored, 0);
  EXPECT_EQ(again->duplicates, 20);
  EXPECT_TRUE(again->evaluations.empty());
  EXPECT_EQ(Dump(*store), before);
  // Twice within one batch: stored once.
  auto fresh = RandomExperiences(5, 1, "f", "op1");
  auto twice = store->RecordExperiences("hexapod", {fresh[0], fresh[0]});
  ASSERT_TRUE(twice.ok());
  EXPECT_EQ(twice->stored, 1);
  EXPECT_EQ(twice->duplicates, 1);
}

TEST_P(RecordTest, AKnownIdWithOtherContentIsAConflictAndChangesNothing) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  auto experiences = RandomExperiences(6, 3, "e", "op1");
  ASSERT_TRUE(store->RecordExperiences("hexapod", {experiences[0]}).ok());
  std::string before = Dump(*store);
  Experience reused = experiences[0];
  reused.performance[0].mean += 1;  // a robot that reused its ids after a reset
  auto result = store->RecordExperiences("hexapod", {experiences[1], experiences[2], reused});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kConflict);
  EXPECT_EQ(result.status().message(),
            "experience_id 'e0' (index 2) is already stored with other content");
  EXPECT_EQ(result.status().details().at("index"), "2");
  EXPECT_EQ(Dump(*store), before);
}

TEST_P(RecordTest, ABatchWithOneBadElementWritesNothing) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  ASSERT_TRUE(store->RecordExperiences("hexapod", RandomExperiences(7, 10, "old", "op1")).ok());
  std::string before = Dump(*store);
  struct Case {
    std::function<void(Experience&)> spoil;
    StatusCode code;
    std::string message;
    std::string field;
  };
  std::vector<Case> cases = {
      {[](Experience& e) { e.performance[5].mean = std::numeric_limits<double>::infinity(); },
       StatusCode::kInvalidArgument, "performance values must be finite numbers",
       "/performance/ssm/mean"},
      {[](Experience& e) { e.state[1] = kAbsent; }, StatusCode::kUnprocessable,
       "missing state feature", "/state/slope_x"},
      {[](Experience& e) { e.configuration = "nope"; }, StatusCode::kUnprocessable,
       "unknown configuration 'nope' in case base 'hexapod'", "/configuration"},
      {[](Experience& e) { e.setup = "sim lab"; }, StatusCode::kUnprocessable,
       "a setup uses letters, digits and _-.: only", "/setup"},
  };
  for (const Case& c : cases) {
    auto batch = RandomExperiences(8, 6, "new", "op2");
    c.spoil(batch[3]);
    auto result = store->RecordExperiences("hexapod", batch);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), c.code);
    EXPECT_EQ(result.status().message(), c.message);
    EXPECT_EQ(result.status().details().at("index"), "3");
    EXPECT_EQ(result.status().details().at("field"), c.field);
    EXPECT_EQ(Dump(*store), before);
  }
  auto unknown = store->RecordExperiences("quadruped", RandomExperiences(8, 1, "x", "op2"));
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(unknown.status().message(), "case base 'quadruped' does not exist");
}

TEST_P(RecordTest, AFeatureAddedLaterCountsOnlyWhereGiven) {
  std::string path = Location("lib.db");
  auto store = MustOpen(path);
  Populate(*store);
  Schema schema = ReferenceHexapodSchema();
  std::mt19937_64 rng(9);
  std::vector<Experience> early;
  for (int i = 0; i < 5; ++i) {
    early.push_back(RandomExperience(rng, schema, "a" + std::to_string(i), "c1", "sim", "op1"));
    early.back().state = {0, 0, 0, 0};
  }
  ASSERT_TRUE(store->RecordExperiences("hexapod", early).ok());
  PerformanceFeature grip{"grip", "1", 0, 1, PerformanceKind::kMeta, Optimum::kMax, {}};
  ASSERT_TRUE(store->AddPerformanceFeature("hexapod", grip).ok());
  Status again = store->AddPerformanceFeature("hexapod", grip);
  EXPECT_EQ(again.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(again.message(), "feature name or alias 'grip' is used twice");
  schema.performance.push_back(grip);
  std::vector<Experience> late;
  for (int i = 0; i < 3; ++i) {
    late.push_back(RandomExperience(rng, schema, "b" + std::to_string(i), "c1", "sim", "op1"));
    late.back().state = {0, 0, 0, 0};
  }
  ASSERT_TRUE(store->RecordExperiences("hexapod", late).ok());
  store.reset();
  store = MustOpen(path);
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  ASSERT_EQ(evaluations->size(), 1u);
  const auto& stats = (*evaluations)[0].stats;
  EXPECT_EQ(stats.n, 8);
  EXPECT_EQ(stats.features[0].count, 8);
  EXPECT_EQ(stats.features[10].count, 3);
  double mean = 0;
  for (const auto& e : late) mean += e.performance[10].mean / 3;
  EXPECT_NEAR(stats.features[10].mean, mean, 1e-12);
  auto content = store->Read("hexapod");
  ASSERT_TRUE(content.ok());
  EXPECT_TRUE(std::isnan(content->casebases[0].experiences[0].performance[10].mean));
}

BBLIB_STORE_TEST_SUITE(RecordTest);

}  // namespace
}  // namespace bblib::testing
