// Durability of the real `bblib serve` process: SIGKILL at a random moment while a client posts
// experiences loses no acknowledged experience and counts none twice, and the file passes
// `PRAGMA integrity_check`; SIGTERM stops the server cleanly within 2 s.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include "storage/store.h"
#include "tests/server/server_fixture.h"
#include "tests/testing/read_only_store.h"
#include "tests/testing/serve_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::ExperienceJson;
using testing::ReadFile;
using testing::TempDir;

// `bblib serve --no-log` on `db`, an OS-chosen port; waits (bounded: 10 s) for its port file.
testing::ServeProcess StartServer(const TempDir& dir, const std::string& db) {
  testing::ServeOptions options;
  options.db = db;
  options.no_log = true;
  options.port_file = dir.File("port");
  options.wait_s = 10;
  return testing::ServeProcess(options);
}

std::string IntegrityCheck(const std::string& db) {
  sqlite3* handle = nullptr;
  sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(handle, "PRAGMA integrity_check", -1, &stmt, nullptr);
  std::string result = sqlite3_step(stmt) == SQLITE_ROW
                           ? reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0))
                           : "no answer";
  sqlite3_finalize(stmt);
  sqlite3_close(handle);
  return result;
}

// SIGTERM: the server exits 0 within 2 s (the issue's bound).
void ExpectStopsCleanlyWithinTwoSeconds(testing::ServeProcess& server) {
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(server.Stop(), 0);
  double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 2.0);
}

TEST(DurabilityTest, KillNineLosesNothingAcknowledged) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  std::set<std::string> acknowledged;
  std::mt19937 rng(2026);
  int posted_total = 0;
  // The batch in flight when the server was killed (never answered) and the last one answered:
  // a client retries the first with the same experience_ids after the restart, and a retry of
  // the second must come back as duplicates. Neither may count twice.
  std::string unanswered, last_acked;
  std::vector<std::string> unanswered_ids;
  int retried = 0;
  auto retry = [&](httplib::Client& client) {
    if (!last_acked.empty()) {
      auto again = client.Post("/v1/casebases/hexapod/experiences", last_acked, "application/json");
      ASSERT_TRUE(again);
      EXPECT_EQ(again->status, 200) << again->body;  // all duplicates: nothing stored
      EXPECT_NE(again->body.find("\"stored\":0"), std::string::npos) << again->body;
    }
    if (unanswered.empty()) return;
    auto r = client.Post("/v1/casebases/hexapod/experiences", unanswered, "application/json");
    ASSERT_TRUE(r);
    ASSERT_TRUE(r->status == 200 || r->status == 201) << r->body;  // 200: it was committed
    acknowledged.insert(unanswered_ids.begin(), unanswered_ids.end());
    unanswered.clear();
    ++retried;
  };
  for (int round = 0; round < 5; ++round) {
    testing::ServeProcess server = StartServer(dir, db);
    ASSERT_GT(server.port(), 0) << "server did not start";
    httplib::Client client("127.0.0.1", server.port());
    client.set_read_timeout(5, 0);
    retry(client);
    if (round == 4) {  // the last start only retries, then stops cleanly
      EXPECT_EQ(server.Stop(), 0);
      break;
    }
    if (round == 0) {
      ASSERT_EQ(client
                    .Post("/v1/casebases/hexapod/behaviors",
                          R"({"name": "p", "type": "parameter", "parameters": {"a": {"b": 1}}})",
                          "application/json")
                    ->status,
                201);
      ASSERT_EQ(client
                    .Post("/v1/casebases/hexapod/configurations",
                          R"({"name": "walk", "merge_type": "wta", "behaviors": {"p": 1}})",
                          "application/json")
                    ->status,
                201);
    }
    std::atomic<bool> stop{false};
    std::set<std::string> acked_now;
    std::thread poster([&] {
      httplib::Client c("127.0.0.1", server.port());
      c.set_read_timeout(5, 0);
      std::mt19937 local(static_cast<unsigned>(round));
      for (int i = 0; i < 5000 && !stop; ++i) {
        int size = 1 + static_cast<int>(local() % 4);
        std::string body = "{\"experiences\": [";
        std::vector<std::string> ids;
        for (int j = 0; j < size; ++j) {
          std::string id = "r" + std::to_string(round) + "-" + std::to_string(i) + "-" +
                           std::to_string(j);
          ids.push_back(id);
          if (j > 0) body += ",";
          body += ExperienceJson(id, 40 + (i % 7), "walk", "op1", 5.0 * (j % 3));
        }
        body += "]}";
        auto r = c.Post("/v1/casebases/hexapod/experiences", body, "application/json");
        if (!r) {  // the server is gone: retried after the restart
          unanswered = body;
          unanswered_ids = ids;
          break;
        }
        if (r->status == 201 || r->status == 200) {
          for (auto& id : ids) acked_now.insert(id);
          last_acked = body;
        }
        ++posted_total;
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + rng() % 500));
    EXPECT_EQ(server.Kill(), -SIGKILL);
    stop = true;
    poster.join();
    acknowledged.insert(acked_now.begin(), acked_now.end());
    EXPECT_EQ(IntegrityCheck(db), "ok") << "round " << round;
  }
  EXPECT_GT(acknowledged.size(), 20u) << "too few writes to prove anything";
  EXPECT_GT(retried, 0) << "no batch was in flight at a kill";
  // Every acknowledged experience is in the library, and every evaluation counts each once.
  auto store = testing::OpenReadOnly(db);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto content = (*store)->Read("hexapod");
  ASSERT_TRUE(content.ok());
  std::set<std::string> stored;
  for (const auto& e : content->casebases[0].experiences) stored.insert(e.experience_id);
  for (const auto& id : acknowledged) EXPECT_EQ(stored.count(id), 1u) << id << " was lost";
  auto evaluations = (*store)->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  std::int64_t n = 0;
  for (const auto& e : *evaluations) n += e.stats.n;
  EXPECT_EQ(n, static_cast<std::int64_t>(stored.size()));
  EXPECT_EQ((*store)->Count("hexapod")->experiences, static_cast<std::int64_t>(stored.size()));
}

TEST(DurabilityTest, SigtermStopsCleanlyWithinTwoSeconds) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  testing::ServeProcess server = StartServer(dir, db);
  ASSERT_GT(server.port(), 0);
  // An idle keep-alive connection must not hold the shutdown.
  httplib::Client client("127.0.0.1", server.port());
  ASSERT_EQ(client.Get("/v1/health")->status, 200);
  ExpectStopsCleanlyWithinTwoSeconds(server);
  EXPECT_EQ(IntegrityCheck(db), "ok");
}

// Connections that hold a worker in the middle of a request must not hold the shutdown either:
// one sent its headers and 10 of 1 000 body bytes, one half a header line; cpp-httplib's
// workers wait in recv for up to the 5 s read timeout there (the stop took 4.7 s before
// HttpServer::Stop shut down the accepted sockets' reads). Exits 0 within 2 s, library intact.
TEST(DurabilityTest, SigtermStopsWithinTwoSecondsWhileClientsHoldHalfSentRequests) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  testing::ServeProcess server = StartServer(dir, db);
  ASSERT_GT(server.port(), 0);
  httplib::Client client("127.0.0.1", server.port());
  ASSERT_EQ(client.Get("/v1/health")->status, 200);
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::vector<std::string> partial = {
      "POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
          "Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"name\": ",
      "GET /v1/health HTTP/1.1\r\nHost: 127.0",
  };
  std::vector<std::unique_ptr<testing::RawConnection>> connections;
  for (const std::string& bytes : partial) {
    connections.push_back(std::make_unique<testing::RawConnection>(server.port()));
    ASSERT_TRUE(connections.back()->connected());
    ASSERT_TRUE(connections.back()->Send(bytes));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the workers wait in recv
  ExpectStopsCleanlyWithinTwoSeconds(server);
  EXPECT_EQ(IntegrityCheck(db), "ok");
}

// The same refusal from the command: before the library is opened, so no file is created.
TEST(DurabilityTest, ANonLoopbackBindWithoutATokenCreatesNoLibrary) {
  TempDir dir;
  const std::string db = dir.File("never.db");
  const std::string out = dir.File("out.txt");
  int raw = std::system((std::string(BBLIB_BIN_DIR) + "/bblib serve --db " + db +
                         " --host 0.0.0.0 --port 0 >" + out + " 2>&1")
                            .c_str());
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 1);
  EXPECT_NE(ReadFile(out).find("--token"), std::string::npos) << ReadFile(out);
  EXPECT_FALSE(std::filesystem::exists(db));
}

// The CLI's --server variants against a running server: import (files resolved locally),
// stats, query, export and forget; a direct write to the held file is refused by name.
TEST(DurabilityTest, CliTalksToARunningServer) {
  TempDir dir;
  std::string db = dir.File("lib.db");
  testing::ServeProcess server = StartServer(dir, db);
  ASSERT_GT(server.port(), 0);
  std::string url = " --server http://127.0.0.1:" + std::to_string(server.port());
  std::string bblib = std::string(BBLIB_BIN_DIR) + "/bblib ";
  std::string examples = std::string(BBLIB_SOURCE_DIR) + "/data/examples/";
  auto run = [&](const std::string& args) {
    std::string out = dir.File("out.txt");
    int raw = std::system((bblib + args + " >" + out + " 2>&1").c_str());
    return std::make_pair(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ReadFile(out));
  };
  auto direct = run("import --db " + db + " " + examples + "paper_example.yml");
  EXPECT_EQ(direct.first, 1);
  EXPECT_NE(direct.second.find("--server"), std::string::npos) << direct.second;
  auto imported = run("import" + url + " " + examples + "paper_example.yml");
  ASSERT_EQ(imported.first, 0) << imported.second;
  auto again = run("import" + url + " " + examples + "paper_example.yml");
  ASSERT_EQ(again.first, 0) << again.second;
  EXPECT_NE(again.second.find("1 already known"), std::string::npos) << again.second;
  auto stats = run("stats" + url);
  ASSERT_EQ(stats.first, 0) << stats.second;
  EXPECT_NE(stats.second.find("velocity_x"), std::string::npos) << stats.second;
  testing::WriteFile(dir.File("q.json"),
                     R"({"state": {"step_hazard": 0, "slope_x": 0, "slope_y": 0, "roughness": 0.1},
                         "task": {"velocity_x": {"value": 45, "weight": 1}}})");
  auto query = run("query" + url + " --json " + dir.File("q.json"));
  ASSERT_EQ(query.first, 0) << query.second;
  EXPECT_NE(query.second.find("planar_rigid_test3"), std::string::npos) << query.second;
  auto exported = run("export" + url + " --format paper");
  ASSERT_EQ(exported.first, 0) << exported.second;
  EXPECT_NE(exported.second.find("context evaluations"), std::string::npos) << exported.second;
  auto forget = run("forget" + url + " --source paper_example");
  ASSERT_EQ(forget.first, 0) << forget.second;
  EXPECT_NE(forget.second.find("1 imported evaluations removed"), std::string::npos)
      << forget.second;
  EXPECT_EQ(server.Stop(), 0);
}

}  // namespace
}  // namespace bblib
