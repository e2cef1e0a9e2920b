// Fault test: the PostgreSQL server is stopped and restarted while a store writes. Calls during
// the outage fail cleanly with kUnavailable, no acknowledged experience is lost, nothing is
// stored twice, and the same store resumes on its own. Needs a cluster it may restart:
// BBLIB_TEST_PG_RESTART="stop command;start command", or pg_virtualenv's (PGVERSION set,
// cluster "regress", pg_ctlcluster). Runs alone (RUN_SERIAL): it cuts every connection.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <thread>

#include "tests/storage/store_fixtures.h"

namespace bblib::testing {
namespace {

TEST(PgFaultTest, AStoreSurvivesAServerRestartWithoutLosingAcknowledgedWrites) {
  auto [stop, start] = PgRestartCommands();
  if (PostgresTestUrl().empty() || stop.empty()) {
    GTEST_SKIP() << "needs a PostgreSQL cluster it may restart: run inside pg_virtualenv "
                    "(./scripts/test) or set BBLIB_TEST_PG_RESTART=\"stop;start\"";
  }
  LibraryPlace place(Backend::kPostgres);
  std::string location = place.Location("lib");
  auto store = MustOpen(location);
  ASSERT_NE(store, nullptr);
  Populate(*store);

  std::atomic<bool> restarted{false}, done{false};
  std::set<std::string> acknowledged, sent;
  std::vector<Status> failures;
  int after_restart = 0;
  std::thread writer([&] {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    for (int batch = 0; !done && std::chrono::steady_clock::now() < deadline; ++batch) {
      auto experiences = RandomExperiences(500 + static_cast<std::uint64_t>(batch), 20,
                                           "b" + std::to_string(batch) + "-", "op1");
      for (const auto& e : experiences) sent.insert(e.experience_id);
      auto report = store->RecordExperiences("hexapod", experiences);
      if (report.ok()) {
        for (const auto& e : experiences) acknowledged.insert(e.experience_id);
        if (restarted && ++after_restart >= 5) done = true;
      } else {
        failures.push_back(report.status());
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(std::system(stop.c_str()), 0) << stop;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(std::system(start.c_str()), 0) << start;
  restarted = true;
  writer.join();

  std::printf("%zu calls failed during the outage (first: %s); %zu experiences acknowledged\n",
              failures.size(), failures.empty() ? "-" : failures[0].ToString().c_str(),
              acknowledged.size());
  EXPECT_GE(after_restart, 5) << "the store did not resume after the restart";
  EXPECT_FALSE(failures.empty()) << "no call met the outage";
  for (const Status& failure : failures) {
    EXPECT_EQ(failure.code(), StatusCode::kUnavailable) << failure.ToString();
    EXPECT_EQ(failure.message().find("password"), std::string::npos);
  }
  // Every acknowledged experience is there, once; a batch whose commit outcome was unknown
  // may be there too, but nothing that was not sent.
  auto content = store->Read("hexapod");
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  std::set<std::string> stored;
  for (const auto& e : content->casebases[0].experiences) {
    EXPECT_TRUE(stored.insert(e.experience_id).second) << "stored twice: " << e.experience_id;
  }
  for (const auto& id : acknowledged) EXPECT_EQ(stored.count(id), 1u) << "lost: " << id;
  for (const auto& id : stored) EXPECT_EQ(sent.count(id), 1u) << "never sent: " << id;
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  std::int64_t n = 0;
  for (const auto& record : *evaluations) n += record.stats.n;
  EXPECT_EQ(n, static_cast<std::int64_t>(stored.size()));
}

}  // namespace
}  // namespace bblib::testing
