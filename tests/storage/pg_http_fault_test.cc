// The fault test over HTTP (issue 9): the real `bblib serve` on the test cluster, clients posting
// experiences continuously (each batch with its experience ids, sent again with the same ids
// after a 503, as a robot would), while PostgreSQL is stopped and started twice. Checks: every
// failure is a clean 503 (Retry-After, the error body, no internal text; no transport error, no
// 500); queries are answered from the snapshot throughout; /v1/health says the database is
// unavailable during the outage and ok after it, and reads from the database are clean 503s;
// writes succeed again on their own within kRecoveryBound of the restart; every acknowledged
// experience is stored exactly once and the evaluations equal a two-pass reference over the
// acknowledged set. Runs alone (RUN_SERIAL).
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "protocol/json_codec.h"
#include "tests/storage/pg_serve_process.h"
#include "tests/storage/store_fixtures.h"

namespace bblib::testing {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr int kClients = 4;
constexpr int kBatch = 5;
constexpr int kOutages = 2;
constexpr auto kOutage = std::chrono::milliseconds(2000);
// Writes succeed again at most this long after PostgreSQL accepts connections again.
constexpr auto kRecoveryBound = std::chrono::seconds(5);
constexpr auto kGiveUp = std::chrono::seconds(60);  // a batch never acknowledged: a failure

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// What the load threads saw, shared under `mutex`.
struct Observations {
  std::mutex mutex;
  std::set<std::string> sent, acknowledged;
  std::vector<Experience> acknowledged_experiences;
  std::vector<std::string> problems;   // anything but 2xx or a clean 503
  int unavailable = 0;                 // clean 503s on writes
  std::map<std::string, int> reasons;  // their messages, the location left out, shortened
  int writes_ok = 0;
  int duplicates = 0;  // acknowledged experiences the server already had (a resend)
  int queries_ok = 0, queries_during_outage = 0;
  int health_unavailable = 0, health_ok_after = 0;
  int reads_unavailable = 0;                              // GET evaluations answered 503
  std::vector<std::pair<Clock::time_point, bool>> probe;  // (when, write acknowledged)

  void Problem(const std::string& what) {
    std::lock_guard lock(mutex);
    if (problems.size() < 20) problems.push_back(what);
  }
};

std::unique_ptr<httplib::Client> Client(int port) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_connection_timeout(5, 0);
  client->set_read_timeout(30, 0);
  client->set_write_timeout(30, 0);
  return client;
}

// Posts `experiences` until acknowledged (2xx), resending the same ids after each clean 503 and
// waiting its Retry-After (capped at `retry_cap`), for up to kGiveUp. Returns whether the batch
// was acknowledged.
bool PostUntilAcknowledged(httplib::Client& client, const std::vector<Experience>& experiences,
                           const Schema& schema, Observations& seen,
                           std::chrono::milliseconds retry_cap, bool probe) {
  std::string body = EncodeExperienceBatchJson(experiences, schema);
  {
    std::lock_guard lock(seen.mutex);
    for (const auto& e : experiences) seen.sent.insert(e.experience_id);
  }
  auto give_up = Clock::now() + kGiveUp;
  while (Clock::now() < give_up) {
    auto res = client.Post("/v1/casebases/hexapod/experiences", body, "application/json");
    auto now = Clock::now();
    if (!res) {
      seen.Problem("transport error " + httplib::to_string(res.error()));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    if (res->status == 200 || res->status == 201) {
      json report = json::parse(res->body, nullptr, false);
      std::lock_guard lock(seen.mutex);
      ++seen.writes_ok;
      if (!report.is_discarded()) seen.duplicates += report.value("duplicates", 0);
      for (const auto& e : experiences) {
        if (seen.acknowledged.insert(e.experience_id).second) {
          seen.acknowledged_experiences.push_back(e);
        }
      }
      if (probe) seen.probe.emplace_back(now, true);
      return true;
    }
    std::string unclean =
        UncleanUnavailable(res->status, res->get_header_value("Retry-After"), res->body);
    if (!unclean.empty()) {
      seen.Problem("write: " + unclean);
      return false;
    }
    {
      std::string message = json::parse(res->body)["error"]["message"];
      std::size_t cut = message.find(": ");  // after the location
      std::string reason = message.substr(cut == std::string::npos ? 0 : cut + 2, 60);
      std::lock_guard lock(seen.mutex);
      ++seen.unavailable;
      ++seen.reasons[reason];
      if (probe) seen.probe.emplace_back(now, false);
    }
    auto wait = std::chrono::seconds(std::atoi(res->get_header_value("Retry-After").c_str()));
    std::this_thread::sleep_for(std::min<Clock::duration>(wait, retry_cap));
  }
  seen.Problem("a batch was not acknowledged within " + std::to_string(kGiveUp.count()) + " s");
  return false;
}

// Two contexts as JSON objects of bin centers (printed from different computations: compared
// to 1e-9).
bool SameContext(const json& a, const json& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [name, value] : a.items()) {
    if (!b.contains(name) || std::fabs(value.get<double>() - b[name].get<double>()) > 1e-9) {
      return false;
    }
  }
  return true;
}

// A query on the reference schema answered from the snapshot.
std::string QueryBody() {
  return R"({"state": {"step_hazard": -0.28, "slope_x": -35, "slope_y": -35, "roughness": 0.1},
             "task": {"velocity_x": {"value": 0, "weight": 1}}, "k": 3})";
}

TEST(PgHttpFaultTest, ServeSurvivesPostgresRestartsUnderLoad) {
  auto [stop, start] = PgRestartCommands();
  if (PostgresTestUrl().empty() || stop.empty()) {
    GTEST_SKIP() << "needs a PostgreSQL cluster it may restart: run inside pg_virtualenv "
                    "(./scripts/test) or set BBLIB_TEST_PG_RESTART=\"stop;start\"";
  }
  LibraryPlace place(Backend::kPostgres);
  std::string location = place.Location("lib");
  {
    auto store = MustOpen(location);
    ASSERT_NE(store, nullptr);
    Populate(*store);
  }
  std::string log = place.File("serve.log");
  ServeProcess server(location, log, {"--threads", "8"});
  ASSERT_GT(server.port(), 0) << ReadFile(log);
  const Schema schema = ReferenceHexapodSchema();

  Observations seen;
  std::atomic<bool> done{false}, outage{false}, recovered_once{false};
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      auto client = Client(server.port());
      for (int b = 0; !done; ++b) {
        auto batch = RandomExperiences(static_cast<std::uint64_t>(1000 * c + b), kBatch,
                                       "r" + std::to_string(c) + "-" + std::to_string(b) + "-",
                                       "robot" + std::to_string(c));
        // A robot keeps a batch until it is acknowledged, however long the outage.
        if (!PostUntilAcknowledged(*client, batch, schema, seen, std::chrono::milliseconds(1000),
                                   false)) {
          return;  // an unclean answer, reported
        }
      }
    });
  }
  // The probe: one new experience every 50 ms, retried every 50 ms, to time the recovery.
  threads.emplace_back([&] {
    auto client = Client(server.port());
    std::mt19937_64 rng(7);
    for (int i = 0; !done; ++i) {
      std::vector<Experience> one = {
          RandomExperience(rng, schema, "probe-" + std::to_string(i), "c3", "sim", "probe")};
      // Finishes its last write, as the clients do.
      PostUntilAcknowledged(*client, one, schema, seen, std::chrono::milliseconds(50), true);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  threads.emplace_back([&] {  // queries: always answered from the snapshot
    auto client = Client(server.port());
    while (!done) {
      auto res = client->Post("/v1/casebases/hexapod/query", QueryBody(), "application/json");
      if (!res || res->status != 200) {
        seen.Problem("query: " + (res ? std::to_string(res->status) + " " + res->body
                                      : httplib::to_string(res.error())));
      } else {
        std::lock_guard lock(seen.mutex);
        ++seen.queries_ok;
        if (outage) ++seen.queries_during_outage;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  threads.emplace_back([&] {  // health: unavailable during the outage, ok after it
    auto client = Client(server.port());
    while (!done) {
      auto res = client->Get("/v1/health");
      if (!res) {
        seen.Problem("health: " + httplib::to_string(res.error()));
      } else if (res->status == 200) {
        std::lock_guard lock(seen.mutex);
        if (recovered_once) ++seen.health_ok_after;
      } else {
        std::string unclean =
            UncleanUnavailable(res->status, res->get_header_value("Retry-After"), res->body);
        json body = json::parse(res->body, nullptr, false);
        if (!unclean.empty()) {
          seen.Problem("health: " + unclean);
        } else if (body["error"]["details"].value("database", "") != "unavailable") {
          seen.Problem("health does not say the database is unavailable: " + res->body);
        } else {
          std::lock_guard lock(seen.mutex);
          ++seen.health_unavailable;
        }
      }
      // A read from the database: 200, or a clean 503 during the outage.
      auto read = client->Get("/v1/casebases/hexapod/evaluations?limit=5");
      if (!read) {
        seen.Problem("evaluations: " + httplib::to_string(read.error()));
      } else if (read->status != 200) {
        std::string unclean =
            UncleanUnavailable(read->status, read->get_header_value("Retry-After"), read->body);
        if (!unclean.empty()) seen.Problem("evaluations: " + unclean);
        std::lock_guard lock(seen.mutex);
        ++seen.reads_unavailable;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });

  std::vector<double> recovery_s, outage_s;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  for (int round = 0; round < kOutages; ++round) {
    auto down = Clock::now();
    ASSERT_EQ(std::system(stop.c_str()), 0) << stop;
    outage = true;
    std::this_thread::sleep_for(kOutage);
    outage = false;
    ASSERT_EQ(std::system(start.c_str()), 0) << start;
    auto up = Clock::now();
    outage_s.push_back(Seconds(up - down));
    // The first acknowledged probe write after PostgreSQL is back.
    double recovered = -1;
    while (Clock::now() - up < kRecoveryBound + std::chrono::seconds(5) && recovered < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::lock_guard lock(seen.mutex);
      for (const auto& [when, ok] : seen.probe) {
        if (ok && when > up) {
          recovered = Seconds(when - up);
          break;
        }
      }
    }
    recovery_s.push_back(recovered);
    recovered_once = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // load after the restart
  }
  done = true;
  for (auto& t : threads) t.join();

  // After the outages the snapshot agrees with the database: each candidate's n is its
  // evaluation's n as stored.
  {
    auto client = Client(server.port());
    auto answer = client->Post("/v1/casebases/hexapod/query", QueryBody(), "application/json");
    ASSERT_TRUE(answer && answer->status == 200);
    json candidates = json::parse(answer->body)["candidates"];
    EXPECT_FALSE(candidates.empty());
    for (const auto& candidate : candidates) {
      const json& evaluation = candidate["evaluation"];
      std::string path = "/v1/casebases/hexapod/evaluations?limit=10000&configuration=" +
                         candidate["configuration"].get<std::string>() +
                         "&setup=" + evaluation["setup"].get<std::string>();
      auto stored = client->Get(path.c_str());
      ASSERT_TRUE(stored && stored->status == 200);
      int found = 0;
      json records = json::parse(stored->body)["evaluations"];
      for (const auto& record : records) {
        if (!SameContext(record["context"], evaluation["context"])) continue;
        ++found;
        EXPECT_EQ(record["n"], evaluation["n"]) << "the snapshot is behind: " << candidate;
      }
      EXPECT_EQ(found, 1) << candidate;
    }
  }
  EXPECT_EQ(server.Stop(), 0) << ReadFile(log);
  std::string server_log = ReadFile(log);
  EXPECT_EQ(server_log.find("internal error"), std::string::npos) << server_log;

  for (int round = 0; round < kOutages; ++round) {
    std::printf(
        "outage %d: PostgreSQL down for %.2f s; first acknowledged write %.3f s after "
        "it was back\n",
        round + 1, outage_s[round], recovery_s[round]);
    EXPECT_GE(recovery_s[round], 0) << "writes did not resume after outage " << round + 1;
    EXPECT_LT(recovery_s[round], Seconds(kRecoveryBound));
  }
  std::printf(
      "%d writes acknowledged (%zu experiences, %d of them duplicates of a resend), "
      "%d clean 503s; %d queries answered (%d during the outages); health: %d "
      "unavailable, %d ok after a restart; %d reads of evaluations answered 503\n",
      seen.writes_ok, seen.acknowledged.size(), seen.duplicates, seen.unavailable, seen.queries_ok,
      seen.queries_during_outage, seen.health_unavailable, seen.health_ok_after,
      seen.reads_unavailable);
  for (const auto& [reason, count] : seen.reasons)
    std::printf("  %4d x %s\n", count, reason.c_str());
  for (const auto& problem : seen.problems) ADD_FAILURE() << problem;
  EXPECT_GT(seen.unavailable, 0) << "no write met an outage";
  EXPECT_GT(seen.queries_during_outage, 0);
  EXPECT_GT(seen.health_unavailable, 0) << "health never reported the outage";
  EXPECT_GT(seen.health_ok_after, 0);
  EXPECT_GT(seen.reads_unavailable, 0);

  // Stored: every acknowledged experience exactly once, nothing that was not sent, and
  // (every batch being resent until acknowledged) nothing that was not acknowledged.
  auto store = MustOpen(location);
  ASSERT_NE(store, nullptr);
  auto content = store->Read("hexapod");
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  std::set<std::string> stored;
  for (const auto& e : content->casebases[0].experiences) {
    EXPECT_TRUE(stored.insert(e.experience_id).second) << "stored twice: " << e.experience_id;
    EXPECT_EQ(seen.sent.count(e.experience_id), 1u) << "never sent: " << e.experience_id;
  }
  for (const auto& id : seen.acknowledged) EXPECT_EQ(stored.count(id), 1u) << "lost: " << id;
  std::printf("%zu experiences stored, %zu acknowledged\n", stored.size(),
              seen.acknowledged.size());
  EXPECT_EQ(stored.size(), seen.acknowledged.size());

  auto reference = TwoPass(schema, seen.acknowledged_experiences);
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok()) << evaluations.status().ToString();
  std::size_t matched = 0;
  for (const auto& record : *evaluations) {
    auto found = reference.find(EvaluationKeyOf(schema, record));
    if (found == reference.end()) {
      ADD_FAILURE() << "an evaluation no acknowledged experience made: " << record.configuration;
      continue;
    }
    ++matched;
    const ReferenceStats& r = found->second;
    EXPECT_EQ(record.stats.n, r.n);
    EXPECT_EQ(record.stats.failures, r.failures);
    for (std::size_t i = 0; i < schema.performance.size(); ++i) {
      const FeatureStats& f = record.stats.features[i];
      EXPECT_EQ(f.count, r.count[i]);
      EXPECT_NEAR(f.mean, r.mean[i], 1e-9 * std::max(1.0, std::fabs(r.mean[i])));
      EXPECT_NEAR(f.m2, r.m2[i], 1e-9 * std::max(1.0, std::fabs(r.m2[i])));
    }
  }
  EXPECT_EQ(matched, reference.size());
}

}  // namespace
}  // namespace bblib::testing
