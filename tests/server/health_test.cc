// GET /v1/health's counts come from a cache (server/service.h HealthCounts): they must equal
// the store's counts after every acknowledged write of every kind, also while other clients
// write at the same time. The store's counts are read with Service::Count (a read connection
// counting rows).
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using nlohmann::json;
using testing::ExperienceJson;
using testing::kPatternJson;
using testing::kWalkJson;
using testing::TestServer;

const char* kQuad = R"({"name": "quad",
    "state_features": [{"name": "slope", "unit": "deg", "min": -30, "max": 30, "step": 5}],
    "performance_features": [{"name": "speed", "unit": "m/s", "min": 0, "max": 2, "kind": "action"}]})";

json Health(httplib::Client& client) {
  auto response = client.Get("/v1/health");
  EXPECT_TRUE(response) << "no response";
  if (!response) return json::object();
  EXPECT_EQ(response->status, 200) << response->body;
  return json::parse(response->body);
}

json StoreCounts(TestServer& server, const std::string& casebase) {
  auto counts = server.service().Count(casebase);
  EXPECT_TRUE(counts.ok()) << counts.status().ToString();
  if (!counts.ok()) return json::object();
  return {{"behaviors", counts->behaviors},     {"configurations", counts->configurations},
          {"contexts", counts->contexts},       {"evaluations", counts->evaluations},
          {"experiences", counts->experiences}, {"aggregates", counts->aggregates},
          {"failures", counts->failures}};
}

// The health body's counts of every case base equal the store's, and it lists `casebases`.
void ExpectHealthIsExact(TestServer& server, httplib::Client& client,
                         const std::vector<std::string>& casebases, const std::string& after) {
  json health = Health(client);
  ASSERT_TRUE(health.contains("casebases")) << after << ": " << health.dump();
  EXPECT_EQ(health["status"], "ok") << after;
  EXPECT_EQ(health["database"], "ok") << after;
  EXPECT_EQ(health["casebases"].size(), casebases.size()) << after << ": " << health.dump();
  for (const auto& name : casebases) {
    EXPECT_EQ(health["casebases"][name], StoreCounts(server, name)) << after;
  }
}

std::string Failed(std::string experience) {
  const std::string ok = "\"outcome\": \"ok\"";
  experience.replace(experience.find(ok), ok.size(), "\"outcome\": \"failure\"");
  return experience;
}

TEST(HealthTest, CountsEqualTheStoreAfterEveryWrite) {
  TestServer server;
  auto client = server.Client();
  const std::string experiences = "/v1/casebases/hexapod/experiences";
  ExpectHealthIsExact(server, client, {"hexapod"}, "a new library");
  ExpectHealthIsExact(server, client, {"hexapod"}, "a second call (cached)");
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
            201);
  ExpectHealthIsExact(server, client, {"hexapod"}, "a behavior");
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", kWalkJson, "application/json")->status,
            201);
  ExpectHealthIsExact(server, client, {"hexapod"}, "a configuration");
  ASSERT_EQ(client.Post(experiences, ExperienceJson("e1", 40), "application/json")->status, 201);
  ExpectHealthIsExact(server, client, {"hexapod"}, "one experience");
  EXPECT_EQ(Health(client)["casebases"]["hexapod"]["experiences"], 1);
  // A batch: a new context, a failure, and a repeat of e1 (a duplicate, not counted again).
  std::string batch = "{\"experiences\": [" + ExperienceJson("e2", 42, "walk", "op1", 10.0) + "," +
                      Failed(ExperienceJson("e3", 20, "walk", "op2")) + "," +
                      ExperienceJson("e1", 40) + "]}";
  auto posted = client.Post(experiences, batch, "application/json");
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 201) << posted->body;
  EXPECT_EQ(json::parse(posted->body)["duplicates"], 1);
  ExpectHealthIsExact(server, client, {"hexapod"}, "a batch");
  json after_batch = Health(client)["casebases"]["hexapod"];
  EXPECT_EQ(after_batch["experiences"], 3);
  EXPECT_EQ(after_batch["failures"], 1);
  ASSERT_EQ(client.Post(experiences, ExperienceJson("e1", 40), "application/json")->status, 200);
  ExpectHealthIsExact(server, client, {"hexapod"}, "a duplicate alone");
  // A refused batch changes nothing (and the counts stay the store's).
  auto refused = client.Post(experiences, "{\"experiences\": [{}]}", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_GE(refused->status, 400) << refused->body;
  ExpectHealthIsExact(server, client, {"hexapod"}, "a refused batch");
  auto forget = client.Delete("/v1/casebases/hexapod/experiences?source=op2");
  ASSERT_EQ(forget->status, 200) << forget->body;
  ExpectHealthIsExact(server, client, {"hexapod"}, "forgetting a source");
  EXPECT_EQ(Health(client)["casebases"]["hexapod"]["failures"], 0);
  ASSERT_EQ(client.Post("/v1/casebases", kQuad, "application/json")->status, 201);
  ExpectHealthIsExact(server, client, {"hexapod", "quad"}, "a new case base");
  auto exported = client.Get("/v1/casebases/hexapod/export");
  ASSERT_EQ(exported->status, 200);
  auto forget_all = client.Delete("/v1/casebases/hexapod/experiences?source=op1");
  ASSERT_TRUE(forget_all);
  ASSERT_EQ(forget_all->status, 200) << forget_all->body;
  ExpectHealthIsExact(server, client, {"hexapod", "quad"}, "forgetting everything");
  EXPECT_EQ(Health(client)["casebases"]["hexapod"]["experiences"], 0);
  auto imported = client.Post("/v1/casebases/hexapod/import", exported->body, "application/json");
  ASSERT_EQ(imported->status, 200) << imported->body;
  ExpectHealthIsExact(server, client, {"hexapod", "quad"}, "an import");
  EXPECT_EQ(Health(client)["casebases"]["hexapod"]["experiences"], 2);
}

// Writers post while readers poll /v1/health: after each acknowledged post, a health call made
// by the same client counts at least every experience acknowledged so far, and at the end the
// counts are the store's.
TEST(HealthTest, CountsIncludeEveryAcknowledgedWriteUnderConcurrency) {
  TestServer server;
  {
    auto client = server.Client();
    ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
              201);
    ASSERT_EQ(
        client.Post("/v1/casebases/hexapod/configurations", kWalkJson, "application/json")->status,
        201);
  }
  constexpr int kWriters = 4;
  constexpr int kPerWriter = 40;
  std::atomic<int> acknowledged{0};
  std::atomic<bool> writing{true};
  std::mutex mutex;
  std::vector<std::string> problems;
  auto problem = [&](std::string text) {
    std::lock_guard lock(mutex);
    problems.push_back(std::move(text));
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      auto client = server.Client();
      for (int i = 0; i < kPerWriter; ++i) {
        std::string id = "w" + std::to_string(w) + "-" + std::to_string(i);
        auto posted = client.Post("/v1/casebases/hexapod/experiences",
                                  ExperienceJson(id, 30 + i, "walk", "op1", 5.0 * (i % 5)),
                                  "application/json");
        if (!posted || posted->status != 201) {
          problem("post " + id + ": " + (posted ? posted->body : "no response"));
          continue;
        }
        int at_least = ++acknowledged;
        auto health = client.Get("/v1/health");
        if (!health || health->status != 200) {
          problem("health after " + id + " failed");
          continue;
        }
        int counted = json::parse(health->body)["casebases"]["hexapod"]["experiences"];
        if (counted < at_least) {
          problem("health after " + id + " counts " + std::to_string(counted) + " < " +
                  std::to_string(at_least) + " acknowledged");
        }
      }
    });
  }
  for (int r = 0; r < 2; ++r) {
    threads.emplace_back([&] {
      auto client = server.Client();
      while (writing) {
        auto health = client.Get("/v1/health");
        if (!health || health->status != 200) problem("a polling health call failed");
      }
    });
  }
  for (int w = 0; w < kWriters; ++w) threads[static_cast<std::size_t>(w)].join();
  writing = false;
  for (std::size_t t = kWriters; t < threads.size(); ++t) threads[t].join();
  EXPECT_TRUE(problems.empty()) << problems.size() << " problems, first: " << problems[0];
  auto client = server.Client();
  ExpectHealthIsExact(server, client, {"hexapod"}, "the concurrent posts");
  EXPECT_EQ(Health(client)["casebases"]["hexapod"]["experiences"], kWriters * kPerWriter);
}

}  // namespace
}  // namespace bblib
