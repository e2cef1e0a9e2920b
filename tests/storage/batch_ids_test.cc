// Contribution ids inside one WriteBatch: RecordExperiences carries the next id from one
// operation to the next (sqlite_store.h), a rolled-back operation and an Apply in between make
// it read the id again, and the library ends up exactly (bit for bit) as the same writes made
// one by one outside a batch.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/library.h"
#include "tests/storage/store_fixtures.h"

namespace bblib {
namespace {

// The writes, in order: experiences 0-4, 5-9 (rolled back in the batch, skipped outside it),
// 10-14, an Apply of 5 more, then 15-19.
std::vector<std::vector<Experience>> Parts() {
  auto all = testing::RandomExperiences(21, 25, "x", "batch");
  std::vector<std::vector<Experience>> parts;
  for (int p = 0; p < 5; ++p) parts.emplace_back(all.begin() + 5 * p, all.begin() + 5 * (p + 1));
  return parts;
}

LibraryContent ApplyContent(Store& store, const std::vector<Experience>& experiences) {
  CaseBaseContent casebase;
  casebase.schema = store.GetCaseBase("hexapod").value();
  casebase.experiences = experiences;
  LibraryContent content;
  content.casebases.push_back(std::move(casebase));
  return content;
}

Status Record(Store& store, const std::vector<Experience>& experiences) {
  auto report = store.RecordExperiences("hexapod", experiences);
  if (!report.ok()) return report.status();
  return report->stored == 5 ? Status::Ok() : Internal("not all stored");
}

TEST(BatchIdsTest, ABatchEqualsTheSameWritesOneByOne) {
  testing::TempDir dir;
  auto parts = Parts();
  auto batched = testing::MustOpen(dir.File("batched.db"));
  auto single = testing::MustOpen(dir.File("single.db"));
  ASSERT_NE(batched, nullptr);
  ASSERT_NE(single, nullptr);
  testing::Populate(*batched);
  testing::Populate(*single);

  std::vector<std::function<Status(Store&)>> ops = {
      [&](Store& s) { return Record(s, parts[0]); },
      [&](Store& s) {
        Status recorded = Record(s, parts[1]);
        return recorded.ok() ? Internal("rolled back on purpose") : recorded;
      },
      [&](Store& s) { return Record(s, parts[2]); },
      [&](Store& s) { return s.Apply(ApplyContent(s, parts[3])).status(); },
      [&](Store& s) { return Record(s, parts[4]); },
  };
  auto results = batched->WriteBatch(ops);
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  ASSERT_EQ(results->size(), 5u);
  for (std::size_t i : {0u, 2u, 3u, 4u}) {
    EXPECT_TRUE((*results)[i].ok()) << i << ": " << (*results)[i].ToString();
  }
  EXPECT_EQ((*results)[1].message(), "rolled back on purpose");

  ASSERT_TRUE(Record(*single, parts[0]).ok());
  ASSERT_TRUE(Record(*single, parts[2]).ok());
  ASSERT_TRUE(single->Apply(ApplyContent(*single, parts[3])).ok());
  ASSERT_TRUE(Record(*single, parts[4]).ok());

  // After close and reopen, the same counts and the same statistics, bit for bit.
  batched.reset();
  single.reset();
  batched = testing::MustOpen(dir.File("batched.db"));
  single = testing::MustOpen(dir.File("single.db"));
  auto a = batched->ListEvaluations("hexapod", {});
  auto b = single->ListEvaluations("hexapod", {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    const EvaluationStats& x = (*a)[i].stats;
    const EvaluationStats& y = (*b)[i].stats;
    EXPECT_EQ((*a)[i].configuration, (*b)[i].configuration);
    EXPECT_EQ((*a)[i].setup, (*b)[i].setup);
    EXPECT_EQ(x.n, y.n);
    EXPECT_EQ(x.failures, y.failures);
    ASSERT_EQ(x.features.size(), y.features.size());
    for (std::size_t f = 0; f < x.features.size(); ++f) {
      EXPECT_EQ(x.features[f], y.features[f]) << i << " feature " << f;
    }
  }
  EXPECT_EQ(batched->Count("hexapod")->experiences, 20);
  EXPECT_EQ(single->Count("hexapod")->experiences, 20);
}

}  // namespace
}  // namespace bblib
