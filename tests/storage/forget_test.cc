// Forget: a source's contributions go, and what they touched is recomputed exactly.
#include <gtest/gtest.h>

#include "core/sha256.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

class ForgetTest : public StoreTest {};

LibraryContent AggregateContent(const std::string& seed, const std::string& source, double mean) {
  Schema schema = ReferenceHexapodSchema();
  Aggregate a;
  a.digest = Sha256Hex(seed);
  a.configuration = "c2";
  a.setup = "real";
  a.source = source;
  a.context.bins.assign(schema.state.size(), 1);
  a.stats.n = 7;
  a.stats.failures = 1;
  a.stats.features.resize(schema.performance.size());
  for (auto& f : a.stats.features) f = FeatureStats::FromAggregate(7, mean, 2, 0.1);
  LibraryContent content;
  content.casebases.push_back({schema, {}, {}, {}, {a}});
  return content;
}

TEST_P(ForgetTest, ForgettingASourceEqualsNeverHavingIt) {
  auto mixed = MustOpen(Location("mixed.db"));
  auto clean = MustOpen(Location("clean.db"));
  Populate(*mixed);
  Populate(*clean);
  // Interleave op1 (kept) and op2 (forgotten) contributions; clean gets op1's in the same order.
  std::int64_t op2_experiences = 0;
  for (int step = 0; step < 6; ++step) {
    auto keep = RandomExperiences(60 + step, 25, "k" + std::to_string(step) + "-", "op1");
    auto drop = RandomExperiences(70 + step, 15, "d" + std::to_string(step) + "-", "op2");
    op2_experiences += 15;
    ASSERT_TRUE(mixed->RecordExperiences("hexapod", drop).ok());
    ASSERT_TRUE(mixed->RecordExperiences("hexapod", keep).ok());
    ASSERT_TRUE(clean->RecordExperiences("hexapod", keep).ok());
    if (step == 2) {
      ASSERT_TRUE(mixed->Apply(AggregateContent("drop", "op2", 30)).ok());
      ASSERT_TRUE(mixed->Apply(AggregateContent("keep", "op1", 10)).ok());
      ASSERT_TRUE(clean->Apply(AggregateContent("keep", "op1", 10)).ok());
    }
  }
  auto before = mixed->ListEvaluations("hexapod", {});
  ASSERT_TRUE(before.ok());
  auto report = mixed->Forget("hexapod", "op2");
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->experiences_removed, op2_experiences);
  EXPECT_EQ(report->aggregates_removed, 1);
  auto after = mixed->ListEvaluations("hexapod", {});
  auto expected = clean->ListEvaluations("hexapod", {});
  ASSERT_TRUE(after.ok() && expected.ok());
  EXPECT_EQ(report->evaluations_removed,
            static_cast<std::int64_t>(before->size() - after->size()));
  EXPECT_EQ(static_cast<std::size_t>(report->evaluations_recomputed), report->evaluations.size());
  EXPECT_GT(report->evaluations_recomputed, 0);
  ASSERT_EQ(after->size(), expected->size());
  for (std::size_t i = 0; i < after->size(); ++i) {
    EXPECT_EQ((*after)[i].configuration, (*expected)[i].configuration);
    EXPECT_EQ((*after)[i].context, (*expected)[i].context);
    EXPECT_EQ((*after)[i].setup, (*expected)[i].setup);
    EXPECT_EQ((*after)[i].stats, (*expected)[i].stats);  // bit for bit
  }
  auto counts = mixed->Count("hexapod");
  auto clean_counts = clean->Count("hexapod");
  EXPECT_EQ(counts->experiences, clean_counts->experiences);
  EXPECT_EQ(counts->failures, clean_counts->failures);

  // An unknown source removes nothing; an empty one is refused.
  std::string dump = Dump(*mixed);
  auto none = mixed->Forget("hexapod", "op404");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->experiences_removed + none->aggregates_removed, 0);
  EXPECT_EQ(Dump(*mixed), dump);
  auto empty = mixed->Forget("hexapod", "");
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(empty.status().message(), "forget needs a source name");
  EXPECT_EQ(Dump(*mixed), dump);
}

BBLIB_STORE_TEST_SUITE(ForgetTest);

}  // namespace
}  // namespace bblib::testing
