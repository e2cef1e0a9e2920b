// Concurrent queries while a writer publishes snapshots never see a half-written state (run it
// under ThreadSanitizer too: -DBBLIB_TSAN=ON).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "query/engine.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

TEST(ConcurrencyTest, QueriesDuringUpdatesSeeWholeSnapshots) {
  RandomLibrary lib = MakeRandomLibrary(77, {});
  // Two probe configurations whose evaluations one batch always updates together.
  for (const char* name : {"probe_a", "probe_b"}) {
    ConfigurationSpec spec = lib.configurations[0];
    spec.name = name;
    lib.configurations.push_back(spec);
    EvaluationRecord e = lib.evaluations[0];
    e.configuration = name;
    e.stats.failures = 0;
    lib.evaluations.push_back(e);
  }
  EvaluationRecord probe_a = lib.evaluations[lib.evaluations.size() - 2];
  EvaluationRecord probe_b = lib.evaluations.back();
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  query::SnapshotHolder holder(*snapshot);

  QueryRequest q;
  q.setups = {probe_a.setup};
  q.k = 1000;
  q.criticize = false;
  std::atomic<bool> done{false};
  std::atomic<int> inconsistent{0}, answers{0};
  auto reader = [&] {
    std::int64_t last = 0;
    while (!done.load()) {
      auto current = holder.Get();
      auto answer = query::Retrieve(*current, q);
      if (!answer.ok()) {
        ++inconsistent;
        continue;
      }
      std::int64_t na = -1, nb = -2;
      for (const auto& c : answer->candidates) {
        if (c.configuration == "probe_a") na = c.evaluation.n;
        if (c.configuration == "probe_b") nb = c.evaluation.n;
      }
      if (na != nb || na < last) ++inconsistent;
      last = na;
      ++answers;
    }
  };
  std::vector<std::thread> readers;
  for (int r = 0; r < 3; ++r) readers.emplace_back(reader);
  for (int generation = 1; generation <= 300; ++generation) {
    probe_a.stats.n = probe_a.stats.n + 1;
    probe_b.stats.n = probe_a.stats.n;
    ASSERT_TRUE(holder.Update({probe_a, probe_b}).ok());
  }
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(inconsistent.load(), 0);
  EXPECT_GT(answers.load(), 0);
  EXPECT_EQ(holder.Get()->evaluation_count(), lib.evaluations.size());
}

}  // namespace
}  // namespace bblib::testing
