// Several `bblib serve` processes (the real binary, 127.0.0.1, OS-chosen ports) on one
// PostgreSQL library: clients post overlapping experiences (the same evaluations, and batches
// retried through another server) to every server at once. Every experience is stored once,
// every evaluation equals a single-threaded reference exactly, and within the catch-up bound
// (docs/deploy.md) a query on each server sees every write, also those made through the
// others, and so do the queries of a read-only server on the same library. Skipped, saying
// why, without a PostgreSQL server (PostgresTestUrl()).
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <pqxx/pqxx>
#include <random>
#include <thread>

#include "protocol/json_codec.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/serve_process.h"

namespace bblib::testing {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

// The follower's poll interval (the default of `bblib serve --follow-ms`) and the rest of the
// bound allowed here: the write queue's wait and one rebuild, with room for a loaded machine.
constexpr int kPollMs = 250;
constexpr int kQueueAndRebuildMs = 750;

// `bblib serve --db URL --no-log --follow-ms N [--read-only]` of this build as a child process
// (stdout and stderr this process's own, 30 s to start); SIGTERM when destroyed.
std::unique_ptr<ServeProcess> StartServer(const std::string& url, const std::string& port_file,
                                          int follow_ms, bool read_only = false) {
  ServeOptions options;
  options.db = url;
  options.no_log = true;
  options.flags = {"--follow-ms", std::to_string(follow_ms)};
  if (read_only) options.flags.push_back("--read-only");
  options.port_file = port_file;
  options.stdout_file = "";
  return std::make_unique<ServeProcess>(options);
}

// Experiences on few contexts (two bins of slope_x and slope_y, the first of the others), so
// that the posts of every client keep updating the same 16 evaluations.
std::vector<Experience> CrowdedExperiences(int count) {
  Schema schema = ReferenceHexapodSchema();
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> bin(0, 1);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<Experience> out;
  for (int i = 0; i < count; ++i) {
    Experience e =
        RandomExperience(rng, schema, "x" + std::to_string(i), "c" + std::to_string(1 + i % 2),
                         i % 3 == 0 ? "real" : "sim", "op1");
    for (std::size_t f = 0; f < schema.state.size(); ++f) {
      int b = schema.state[f].name == "slope_x" || schema.state[f].name == "slope_y" ? bin(rng) : 0;
      e.state[f] = schema.state[f].min + (b + jitter(rng)) * schema.state[f].step;
    }
    out.push_back(std::move(e));
  }
  return out;
}

// The query whose best candidate for `record`'s configuration is `record` itself: its context's
// bin centers, its setup only, no criticism.
std::string QueryFor(const Schema& schema, const EvaluationRecord& record) {
  json state = json::object();
  for (std::size_t f = 0; f < schema.state.size(); ++f) {
    state[schema.state[f].name] = record.context.Value(schema, f);
  }
  json query = {{"state", state},
                {"setups", {record.setup}},
                {"prefer_real", false},
                {"criticize", false},
                {"k", 10}};
  return query.dump();
}

// How many of `truth`'s evaluations the server at `port` answers with a different n (or not at
// all); -1 when a query fails.
int StaleOn(int port, const Schema& schema, const std::vector<EvaluationRecord>& truth) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(5, 0);
  int stale = 0;
  for (const auto& record : truth) {
    auto r =
        client.Post("/v1/casebases/hexapod/query", QueryFor(schema, record), "application/json");
    if (!r || r->status != 200) return -1;
    json answer = json::parse(r->body);
    bool seen = false;
    for (const auto& c : answer["candidates"]) {
      if (c["configuration"] == record.configuration &&
          c["evaluation"]["n"].get<std::int64_t>() == record.stats.n) {
        seen = true;
      }
    }
    stale += seen ? 0 : 1;
  }
  return stale;
}

struct Totals {
  std::int64_t stored = 0, duplicates = 0, sent = 0, posts = 0, retries = 0;
  std::vector<std::string> errors;
};

class PgMultiServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (PostgresTestUrl().empty()) {
      GTEST_SKIP() << "no PostgreSQL server for tests: set BBLIB_TEST_PG_URL or PGHOST "
                      "(./scripts/test runs the suite inside pg_virtualenv)";
    }
  }
  LibraryPlace place_{Backend::kPostgres};
};

TEST_F(PgMultiServerTest, OverlappingPostsToThreeServersMatchASingleThreadedReference) {
  constexpr int kServers = 3, kClientsPerServer = 2, kExperiences = 600, kWindow = 300;
  Schema schema = ReferenceHexapodSchema();
  std::string url = place_.Location("lib");
  { Populate(*MustOpen(url)); }
  std::vector<std::unique_ptr<ServeProcess>> servers;
  for (int s = 0; s < kServers; ++s) {
    servers.push_back(StartServer(url, place_.File("port" + std::to_string(s)), kPollMs));
    ASSERT_GT(servers.back()->port(), 0) << "server " << s << " did not start";
  }
  // A read-only server takes no writes but follows the others all the same.
  servers.push_back(StartServer(url, place_.File("port_ro"), kPollMs, true));
  ASSERT_GT(servers.back()->port(), 0) << "the read-only server did not start";
  auto experiences = CrowdedExperiences(kExperiences);

  // Client k posts a window of 300 experiences (each experience is in three windows), in its
  // own order, in batches of 1..12, to server k % 3; a quarter of its batches it posts again
  // through the next server, as a runner retrying after a lost answer would.
  Totals totals;
  std::mutex totals_mutex;
  std::vector<std::thread> clients;
  for (int k = 0; k < kServers * kClientsPerServer; ++k) {
    clients.emplace_back([&, k] {
      std::mt19937_64 rng(static_cast<std::uint64_t>(1000 + k));
      std::vector<Experience> mine;
      for (int i = 0; i < kWindow; ++i) mine.push_back(experiences[(k * 100 + i) % kExperiences]);
      std::shuffle(mine.begin(), mine.end(), rng);
      Totals local;
      auto post = [&](int server, const std::vector<Experience>& batch, bool retry) {
        httplib::Client client("127.0.0.1", servers[static_cast<std::size_t>(server)]->port());
        client.set_read_timeout(30, 0);
        auto r = client.Post("/v1/casebases/hexapod/experiences",
                             EncodeExperienceBatchJson(batch, schema), "application/json");
        if (!r || (r->status != 200 && r->status != 201)) {
          local.errors.push_back(r ? std::to_string(r->status) + " " + r->body : "no answer");
          return;
        }
        json report = json::parse(r->body);
        local.stored += report["stored"].get<std::int64_t>();
        local.duplicates += report["duplicates"].get<std::int64_t>();
        local.sent += static_cast<std::int64_t>(batch.size());
        ++local.posts;
        if (retry) {
          ++local.retries;
          if (report["stored"].get<std::int64_t>() != 0) {
            local.errors.push_back("a retried batch stored something");
          }
        }
      };
      std::uniform_int_distribution<std::size_t> size(1, 12);
      for (std::size_t i = 0; i < mine.size();) {
        std::size_t n = std::min(size(rng), mine.size() - i);
        std::vector<Experience> batch(mine.begin() + static_cast<std::ptrdiff_t>(i),
                                      mine.begin() + static_cast<std::ptrdiff_t>(i + n));
        post(k % kServers, batch, false);
        if (rng() % 4 == 0) post((k + 1) % kServers, batch, true);
        i += n;
      }
      std::lock_guard<std::mutex> lock(totals_mutex);
      totals.stored += local.stored;
      totals.duplicates += local.duplicates;
      totals.sent += local.sent;
      totals.posts += local.posts;
      totals.retries += local.retries;
      for (auto& e : local.errors) totals.errors.push_back(e);
    });
  }
  for (auto& c : clients) c.join();
  Clock::time_point last_ack = Clock::now();
  ASSERT_TRUE(totals.errors.empty())
      << totals.errors.size() << " failed posts, first: " << totals.errors.front();
  EXPECT_GT(totals.retries, 20);
  EXPECT_EQ(totals.stored, kExperiences);  // each experience stored by exactly one post
  EXPECT_GT(totals.sent, static_cast<std::int64_t>(kServers * kClientsPerServer * kWindow));
  EXPECT_EQ(totals.stored + totals.duplicates, totals.sent);  // each one stored or duplicate

  // Within the bound every server's queries see every write, whichever server took it.
  auto store = MustOpen(url);
  auto truth = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  ASSERT_EQ(truth->size(), 16u);
  for (int s = 0; s <= kServers; ++s) {  // the writing servers and the read-only one
    int stale = 0;
    double waited_ms = 0;
    do {
      stale = StaleOn(servers[static_cast<std::size_t>(s)]->port(), schema, *truth);
      waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - last_ack).count();
      if (stale != 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (stale != 0 && waited_ms < 10'000);
    EXPECT_EQ(stale, 0) << "server " << s << " after " << waited_ms << " ms";
    EXPECT_LE(waited_ms, kPollMs + kQueueAndRebuildMs) << "server " << s;
    std::printf("server %d: every write visible to its queries %.0f ms after the last answer\n", s,
                waited_ms);
  }

  // The library holds each experience once, and each evaluation equals the fold of its
  // experiences in commit (contribution id) order by one writer: an SQLite library fed them in
  // that order, one at a time. Counts also equal an order-free two-pass reference.
  std::vector<std::string> order;
  {
    pqxx::connection connection(url);
    pqxx::work work(connection);
    for (const auto& row : work.exec("SELECT experience_id FROM experiences ORDER BY id")) {
      order.push_back(row[0].c_str());
    }
  }
  ASSERT_EQ(order.size(), static_cast<std::size_t>(kExperiences));
  std::map<std::string, const Experience*> by_id;
  for (const auto& e : experiences) by_id[e.experience_id] = &e;
  auto reference = MustOpen(place_.File("reference.db"));
  Populate(*reference);
  for (const auto& id : order) {
    ASSERT_EQ(by_id.count(id), 1u) << id;
    ASSERT_TRUE(reference->RecordExperiences("hexapod", {*by_id[id]}).ok());
  }
  auto expected = reference->ListEvaluations("hexapod", {});
  ASSERT_TRUE(expected.ok());
  ASSERT_EQ(expected->size(), truth->size());
  std::map<std::string, EvaluationRecord> wanted;
  for (const auto& record : *expected) wanted[EvaluationKeyOf(schema, record)] = record;
  auto two_pass = TwoPass(schema, experiences);
  for (const EvaluationRecord& got : *truth) {
    ASSERT_EQ(wanted.count(EvaluationKeyOf(schema, got)), 1u) << EvaluationKeyOf(schema, got);
    const EvaluationRecord& want = wanted[EvaluationKeyOf(schema, got)];
    EXPECT_EQ(got.stats.n, want.stats.n);
    EXPECT_EQ(got.stats.failures, want.stats.failures);
    const ReferenceStats& r = two_pass[EvaluationKeyOf(schema, got)];
    EXPECT_EQ(got.stats.n, r.n);
    EXPECT_EQ(got.stats.failures, r.failures);
    for (std::size_t f = 0; f < schema.performance.size(); ++f) {
      EXPECT_EQ(got.stats.features[f].count, want.stats.features[f].count);
      EXPECT_EQ(got.stats.features[f].mean, want.stats.features[f].mean);  // bit for bit
      EXPECT_EQ(got.stats.features[f].m2, want.stats.features[f].m2);
      EXPECT_EQ(got.stats.features[f].count, r.count[f]);
      EXPECT_NEAR(got.stats.features[f].mean, r.mean[f],
                  1e-9 * std::max(1.0, std::fabs(r.mean[f])));
    }
  }
  EXPECT_EQ(store->Count("hexapod")->experiences, kExperiences);
}

}  // namespace
}  // namespace bblib::testing
