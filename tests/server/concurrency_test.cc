// Many clients posting overlapping experiences (the same evaluations, retries of the same ids)
// at once: the final counts equal a single-threaded reference exactly, the means and spreads to
// the last bits that the order of floating-point accumulation can change (1e-12 relative).
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <thread>

#include "core/stats.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using testing::ExperienceJson;
using testing::TestServer;

TEST(ConcurrencyTest, OverlappingWritersEqualASingleThreadedReference) {
  TestServer server;
  auto setup = server.Client();
  ASSERT_EQ(setup
                .Post("/v1/casebases/hexapod/behaviors",
                      R"({"name": "p", "type": "parameter", "parameters": {"a": {"b": 1}}})",
                      "application/json")
                ->status,
            201);
  ASSERT_EQ(setup
                .Post("/v1/casebases/hexapod/configurations",
                      R"({"name": "walk", "merge_type": "wta", "behaviors": {"p": 1}})",
                      "application/json")
                ->status,
            201);
  constexpr int kThreads = 8;
  constexpr int kPerThread = 120;
  // Experience i goes to context i % 4 (slope_x 0, 5, 10, 15) with velocity 30 + (i * 7) % 23.
  // Each thread posts its own ids and re-posts the previous thread's ids (retries).
  auto id = [](int t, int i) { return "t" + std::to_string(t) + "-" + std::to_string(i); };
  auto velocity = [](int t, int i) { return 30.0 + ((t * kPerThread + i) * 7) % 23; };
  auto slope = [](int i) { return 5.0 * (i % 4); };
  std::atomic<int> failures{0};
  std::atomic<int> duplicates{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      auto client = server.Client();
      for (int i = 0; i < kPerThread; ++i) {
        for (int who : {t, (t + kThreads - 1) % kThreads}) {
          auto r = client.Post("/v1/casebases/hexapod/experiences",
                               ExperienceJson(id(who, i), velocity(who, i), "walk", "op1", slope(i)),
                               "application/json");
          if (!r || (r->status != 201 && r->status != 200)) {
            ++failures;
          } else if (r->status == 200) {
            ++duplicates;
          }
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(duplicates.load(), kThreads * kPerThread);  // every id was posted twice
  // Reference: the same experiences, one thread, in a fixed order.
  std::map<int, FeatureStats> reference;
  std::map<int, std::int64_t> counts;
  for (int t = 0; t < kThreads; ++t) {
    for (int i = 0; i < kPerThread; ++i) {
      reference[i % 4].Add(velocity(t, i));
      ++counts[i % 4];
    }
  }
  auto evaluations = server.service().ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  ASSERT_EQ(evaluations->size(), 4u);
  auto schema = ReferenceHexapodSchema();
  for (const auto& e : *evaluations) {
    int context = e.context.bins[1] - schema.state[1].Bin(0);  // slope_x bin offset from 0
    ASSERT_TRUE(reference.count(context)) << context;
    EXPECT_EQ(e.stats.n, counts[context]);
    EXPECT_EQ(e.stats.features[0].count, counts[context]);
    EXPECT_NEAR(e.stats.features[0].mean, reference[context].mean,
                1e-12 * reference[context].mean);
    EXPECT_NEAR(e.stats.features[0].m2, reference[context].m2, 1e-9 * reference[context].m2);
  }
  EXPECT_EQ(server.service().Count("hexapod")->experiences, kThreads * kPerThread);
}

}  // namespace
}  // namespace bblib
