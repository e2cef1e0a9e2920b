// PrepareQueryInto reuses one PreparedQuery from query to query (Retrieve keeps one per thread):
// what it prepares must equal a fresh PrepareQuery whatever the object held before, also after
// a request it refused half way.
#include <gtest/gtest.h>

#include <cmath>

#include "query/engine.h"
#include "query/prepared_query.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

void ExpectSamePrepared(const query::PreparedQuery& a, const query::PreparedQuery& b,
                        const std::string& label) {
  EXPECT_EQ(a.request, b.request) << label;
  EXPECT_EQ(a.state_features, b.state_features) << label;
  EXPECT_EQ(a.state_targets, b.state_targets) << label;
  EXPECT_EQ(a.state_weights, b.state_weights) << label;
  EXPECT_EQ(a.state_weight_sum, b.state_weight_sum) << label;
  EXPECT_EQ(a.scan_targets, b.scan_targets) << label;
  EXPECT_EQ(a.scan_weights, b.scan_weights) << label;
  EXPECT_EQ(a.task_features, b.task_features) << label;
  EXPECT_EQ(a.task_targets, b.task_targets) << label;
  EXPECT_EQ(a.task_weights, b.task_weights) << label;
  EXPECT_EQ(a.task_weight_sum, b.task_weight_sum) << label;
  EXPECT_EQ(a.scan_task_targets, b.scan_task_targets) << label;
  EXPECT_EQ(a.scan_task_weights, b.scan_task_weights) << label;
  EXPECT_EQ(a.missing_error, b.missing_error) << label;
  EXPECT_EQ(a.admitted, b.admitted) << label;
  EXPECT_EQ(a.is_real, b.is_real) << label;
  EXPECT_EQ(a.is_sim, b.is_sim) << label;
  EXPECT_EQ(a.all_admitted, b.all_admitted) << label;
  EXPECT_EQ(a.admitted_bits, b.admitted_bits) << label;
  EXPECT_EQ(a.admitted_real_bits, b.admitted_real_bits) << label;
  EXPECT_EQ(a.real_bits_exact, b.real_bits_exact) << label;
}

// Every number compared exactly (the same request on the same snapshot).
void ExpectIdentical(const Answer& a, const Answer& b, const std::string& label) {
  ASSERT_EQ(a.choice.has_value(), b.choice.has_value()) << label;
  if (a.choice) {
    EXPECT_EQ(a.choice->configuration, b.choice->configuration) << label;
    EXPECT_EQ(a.choice->parameters, b.choice->parameters) << label;
  }
  EXPECT_EQ(a.similarity, b.similarity) << label;
  EXPECT_EQ(a.reason, b.reason) << label;
  ASSERT_EQ(a.candidates.size(), b.candidates.size()) << label;
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].configuration, b.candidates[i].configuration) << label;
    EXPECT_EQ(a.candidates[i].similarity, b.candidates[i].similarity) << label;
    EXPECT_EQ(a.candidates[i].state_similarity, b.candidates[i].state_similarity) << label;
    EXPECT_EQ(a.candidates[i].task_similarity, b.candidates[i].task_similarity) << label;
    EXPECT_EQ(a.candidates[i].evaluation.context, b.candidates[i].evaluation.context) << label;
  }
  ASSERT_EQ(a.rejected.size(), b.rejected.size()) << label;
  for (std::size_t i = 0; i < a.rejected.size(); ++i) {
    EXPECT_EQ(a.rejected[i].configuration, b.rejected[i].configuration) << label;
  }
  ASSERT_EQ(a.explain_state.size(), b.explain_state.size()) << label;
  for (std::size_t i = 0; i < a.explain_state.size(); ++i) {
    EXPECT_EQ(a.explain_state[i].contribution, b.explain_state[i].contribution) << label;
  }
  ASSERT_EQ(a.explain_task.size(), b.explain_task.size()) << label;
  for (std::size_t i = 0; i < a.explain_task.size(); ++i) {
    EXPECT_EQ(a.explain_task[i].contribution, b.explain_task[i].contribution) << label;
  }
}

TEST(PreparedQueryTest, ReusedObjectPreparesAsAFreshOne) {
  RandomLibrary lib = MakeRandomLibrary(17, {});
  auto snapshot =
      query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
  const auto& setups = (*snapshot)->setups();
  ASSERT_GT(setups.size(), 1u);
  query::PreparedQuery reused;
  int refused = 0;
  for (int i = 0; i < 200; ++i) {
    QueryRequest request = MakeRandomQuery(5000 + static_cast<std::uint64_t>(i), lib.schema);
    if (i % 3 == 1) request.setups = {setups[static_cast<std::size_t>(i) % setups.size()]};
    if (i % 7 == 3 && !request.task.empty()) {
      request.task.back().weight = -1;  // refused after the state terms are prepared
    }
    if (i % 11 == 5) request.missing = MissingPolicy::kCurious;
    const std::string label = "query " + std::to_string(i);
    auto fresh = query::PrepareQuery(request, lib.schema, setups);
    Status status = query::PrepareQueryInto(request, lib.schema, setups, &reused);
    ASSERT_EQ(status.ok(), fresh.ok()) << label;
    if (!fresh.ok()) {
      ++refused;
      EXPECT_EQ(status.code(), fresh.status().code()) << label;
      EXPECT_EQ(status.message(), fresh.status().message()) << label;
      EXPECT_EQ(status.details(), fresh.status().details()) << label;
      continue;
    }
    ExpectSamePrepared(reused, *fresh, label);
  }
  EXPECT_GT(refused, 10);
}

// Retrieve prepares into its thread's object: an answer after a refused request, and after a
// request of more features, equals the answer of the same request on its own.
TEST(PreparedQueryTest, RetrieveAfterOtherRequestsAnswersTheSame) {
  RandomLibrary lib = MakeRandomLibrary(23, {});
  auto snapshot =
      query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
  QueryRequest request = MakeRandomQuery(1, lib.schema);
  auto alone = query::Retrieve(**snapshot, request);
  ASSERT_TRUE(alone.ok()) << alone.status().ToString();
  for (int i = 0; i < 20; ++i) {
    QueryRequest other = MakeRandomQuery(100 + static_cast<std::uint64_t>(i), lib.schema);
    if (i % 2 == 0 && !other.state.empty()) other.state.back().value = std::nan("");
    (void)query::Retrieve(**snapshot, other);
    auto again = query::Retrieve(**snapshot, request);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    ExpectIdentical(*again, *alone, "after request " + std::to_string(i));
  }
}

}  // namespace
}  // namespace bblib::testing
