// Evaluations written once per batch (SqliteStore::WriteBatchFrom, pending_evaluations.h):
// each operation's report is still exact, reads inside the batch see what the earlier
// operations did, and a failing operation in the middle leaves no trace in the evaluation rows
// (also after it wrote them for a read, and inside a nested batch), bit for bit against a
// library that recorded the surviving experiences one call at a time. Real files, reopened.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/storage/store_fixtures.h"

namespace bblib {
namespace {

std::string KeyOf(const EvaluationRecord& r) {
  std::string key = r.configuration + "|" + r.setup;
  for (int bin : r.context.bins) key += "," + std::to_string(bin);
  return key;
}

// Every evaluation of `a` equals the one of `b` (== on each double).
void ExpectSameEvaluations(Store& a, Store& b) {
  auto x = a.ListEvaluations("hexapod", {});
  auto y = b.ListEvaluations("hexapod", {});
  ASSERT_TRUE(x.ok() && y.ok());
  ASSERT_EQ(x->size(), y->size());
  for (std::size_t i = 0; i < x->size(); ++i) {
    EXPECT_EQ(KeyOf((*x)[i]), KeyOf((*y)[i]));
    EXPECT_EQ((*x)[i].stats, (*y)[i].stats) << KeyOf((*x)[i]);
  }
  auto cx = a.Count("hexapod");
  auto cy = b.Count("hexapod");
  ASSERT_TRUE(cx.ok() && cy.ok());
  EXPECT_EQ(cx->experiences, cy->experiences);
  EXPECT_EQ(cx->evaluations, cy->evaluations);
  EXPECT_EQ(cx->failures, cy->failures);
}

TEST(BatchEvaluationsTest, FailingOperationsLeaveNoTraceInTheEvaluations) {
  testing::TempDir dir;
  auto experiences = testing::RandomExperiences(31, 40, "e", "op");
  auto doomed = testing::RandomExperiences(32, 6, "d", "op");
  auto batched = testing::MustOpen(dir.File("batched.db"));
  auto single = testing::MustOpen(dir.File("single.db"));
  ASSERT_NE(batched, nullptr);
  ASSERT_NE(single, nullptr);
  testing::Populate(*batched);
  testing::Populate(*single);

  // The reference: each surviving experience in its own call, and the evaluation it touched
  // as it was right after that call (what each operation of the batch must report).
  std::vector<EvaluationRecord> after_each;
  for (const Experience& e : experiences) {
    auto report = single->RecordExperiences("hexapod", {e});
    ASSERT_TRUE(report.ok());
    ASSERT_EQ(report->evaluations.size(), 1u);
    after_each.push_back(report->evaluations[0]);
  }

  std::vector<RecordReport> reports(experiences.size());
  std::vector<std::size_t> listed_sizes;
  std::vector<std::function<Status(Store&)>> ops;
  for (std::size_t i = 0; i < experiences.size(); ++i) {
    ops.push_back([&, i](Store& s) {
      auto report = s.RecordExperiences("hexapod", {experiences[i]});
      if (!report.ok()) return report.status();
      reports[i] = *report;
      return Status::Ok();
    });
    if (i == 7) {
      // Pools experiences into the shared evaluations, then fails.
      ops.push_back([&](Store& s) {
        auto first = s.RecordExperiences("hexapod", {doomed[0], doomed[1]});
        if (!first.ok()) return first.status();
        return Internal("failed after recording");
      });
    }
    if (i == 15) {
      // Records, has the rows written by a read, then fails: the rows and the pending
      // evaluations go back to what the earlier operations left.
      ops.push_back([&](Store& s) {
        if (!s.RecordExperiences("hexapod", {doomed[2]}).ok()) return Internal("not recorded");
        auto listed = s.ListEvaluations("hexapod", {});
        if (!listed.ok()) return listed.status();
        listed_sizes.push_back(listed->size());
        if (!s.RecordExperiences("hexapod", {doomed[3]}).ok()) return Internal("not recorded");
        return Internal("failed after a read");
      });
    }
    if (i == 22) {
      // A nested batch whose second operation fails alone; then the outer one fails too.
      ops.push_back([&](Store& s) {
        std::vector<std::function<Status(Store&)>> inner = {
            [&](Store& t) { return t.RecordExperiences("hexapod", {doomed[4]}).status(); },
            [&](Store& t) {
              (void)t.RecordExperiences("hexapod", {doomed[5]});
              return Internal("inner failure");
            },
        };
        auto results = s.WriteBatch(inner);
        if (!results.ok()) return results.status();
        if ((*results)[0].ok() && !(*results)[1].ok()) return Internal("outer failure");
        return Internal("unexpected inner results");
      });
    }
    if (i == 30) {
      // Reads inside the batch see every earlier operation's evaluations.
      ops.push_back([&](Store& s) {
        auto counts = s.Count("hexapod");
        if (!counts.ok()) return counts.status();
        return counts->experiences == 31 ? Status::Ok() : Internal("wrong count");
      });
    }
  }
  auto results = batched->WriteBatch(ops);
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  ASSERT_EQ(results->size(), ops.size());
  std::size_t failed = 0;
  for (const Status& status : *results) failed += status.ok() ? 0 : 1;
  EXPECT_EQ(failed, 3u);
  EXPECT_EQ(listed_sizes.size(), 1u);

  // Each operation's report is the evaluation as it stood after that operation.
  for (std::size_t i = 0; i < experiences.size(); ++i) {
    ASSERT_EQ(reports[i].stored, 1) << i;
    ASSERT_EQ(reports[i].evaluations.size(), 1u) << i;
    EXPECT_EQ(KeyOf(reports[i].evaluations[0]), KeyOf(after_each[i])) << i;
    EXPECT_EQ(reports[i].evaluations[0].stats, after_each[i].stats) << i;
  }
  ExpectSameEvaluations(*batched, *single);

  // The same after close and reopen, and the next batch starts from the committed rows.
  batched.reset();
  batched = testing::MustOpen(dir.File("batched.db"));
  ASSERT_NE(batched, nullptr);
  ExpectSameEvaluations(*batched, *single);
  auto more = testing::RandomExperiences(33, 10, "m", "op");
  std::vector<std::function<Status(Store&)>> next;
  for (const Experience& e : more) {
    next.push_back([&e](Store& s) { return s.RecordExperiences("hexapod", {e}).status(); });
    ASSERT_TRUE(single->RecordExperiences("hexapod", {e}).ok());
    // Forget rewrites evaluation rows: the pending ones are written first.
    if (&e == &more[4]) {
      next.push_back([](Store& s) { return s.Forget("hexapod", "nobody").status(); });
    }
  }
  ASSERT_TRUE(batched->WriteBatch(next).ok());
  ExpectSameEvaluations(*batched, *single);
}

}  // namespace
}  // namespace bblib
