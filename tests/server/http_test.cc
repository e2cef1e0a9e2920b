// The HTTP API in-process: every route, its status codes and error bodies, and that a refused
// request leaves the library unchanged.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using nlohmann::json;
using testing::ExperienceJson;
using testing::kPatternJson;
using testing::kWalkJson;
using testing::RawConnection;
using testing::TestServer;

json Body(const httplib::Result& r) { return json::parse(r->body); }

void ExpectError(const httplib::Result& r, int status, const std::string& code,
                 const std::string& field = "") {
  ASSERT_TRUE(r) << "no response";
  EXPECT_EQ(r->status, status) << r->body;
  json body = json::parse(r->body);
  ASSERT_TRUE(body.contains("error")) << r->body;
  EXPECT_EQ(body["error"]["code"], code) << r->body;
  EXPECT_TRUE(body["error"]["message"].is_string());
  if (!field.empty()) {
    EXPECT_EQ(body["error"]["details"]["field"], field) << r->body;
  }
}

std::int64_t Experiences(TestServer& server) {
  return server.service().Count("hexapod")->experiences;
}

void Seed(TestServer& server) {
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
            201);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", kWalkJson, "application/json")->status,
            201);
}

TEST(HttpTest, HealthAndCaseBases) {
  TestServer server;
  auto client = server.Client();
  auto health = client.Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  json body = Body(health);
  EXPECT_EQ(body["status"], "ok");
  EXPECT_EQ(body["library"].get<std::string>().size(), 36u);
  EXPECT_TRUE(body["casebases"].contains("hexapod"));
  auto list = client.Get("/v1/casebases");
  EXPECT_EQ(Body(list)["casebases"][0]["name"], "hexapod");
  auto one = client.Get("/v1/casebases/hexapod");
  EXPECT_EQ(Body(one)["schema"]["state_features"].size(), 4u);
  ExpectError(client.Get("/v1/casebases/nope"), 404, "not_found");
}

TEST(HttpTest, UnknownRoutesAndMethods) {
  TestServer server;
  auto client = server.Client();
  ExpectError(client.Get("/v2/whatever"), 404, "not_found");
  auto wrong = client.Delete("/v1/health");
  ExpectError(wrong, 405, "method_not_allowed");
  EXPECT_EQ(wrong->get_header_value("Allow"), "GET");
}

TEST(HttpTest, CreateCaseBaseValidates) {
  TestServer server;
  auto client = server.Client();
  const char* schema = R"({"name": "quad",
    "state_features": [{"name": "slope", "unit": "deg", "min": -30, "max": 30, "step": 5}],
    "performance_features": [{"name": "speed", "unit": "m/s", "min": 0, "max": 2, "kind": "action"}]})";
  EXPECT_EQ(client.Post("/v1/casebases", schema, "application/json")->status, 201);
  ExpectError(client.Post("/v1/casebases", schema, "application/json"), 409, "conflict");
  const char* bad = R"({"name": "bad",
    "state_features": [{"name": "slope", "unit": "deg", "min": 30, "max": -30, "step": 5}],
    "performance_features": [{"name": "speed", "unit": "m/s", "min": 0, "max": 2, "kind": "action"}]})";
  ExpectError(client.Post("/v1/casebases", bad, "application/json"), 422, "unprocessable");
  EXPECT_EQ(Body(client.Get("/v1/casebases"))["casebases"].size(), 2u);
}

TEST(HttpTest, SchemaGrowsByAFeature) {
  TestServer server;
  auto client = server.Client();
  auto added = client.Post("/v1/casebases/hexapod/features",
                           R"({"state_feature": {"name": "ground_hardness", "unit": "1", "min": 0,
                                                 "max": 1, "step": 0.25}})",
                           "application/json");
  ASSERT_EQ(added->status, 201) << added->body;
  EXPECT_EQ(Body(added)["state_features"].size(), 5u);
  ExpectError(client.Post("/v1/casebases/hexapod/features",
                          R"({"state_feature": {"name": "ground_hardness", "unit": "1", "min": 0,
                                                "max": 1, "step": 0.25}})",
                          "application/json"),
              422, "unprocessable");
  ExpectError(client.Post("/v1/casebases/hexapod/features",
                          R"({"performance_feature": {"name": "grip", "unit": "1", "min": 2,
                                                      "max": 1, "kind": "action"}})",
                          "application/json"),
              422, "unprocessable");
  ExpectError(client.Post("/v1/casebases/hexapod/features", R"({})", "application/json"), 400,
              "invalid_argument", "/state_feature");
  EXPECT_EQ(Body(client.Get("/v1/casebases/hexapod"))["schema"]["state_features"].size(), 5u);
}

TEST(HttpTest, BehaviorsAreIdempotentAndConflictsAre409) {
  TestServer server;
  auto client = server.Client();
  EXPECT_EQ(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
            201);
  EXPECT_EQ(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
            200);
  std::string other = kPatternJson;
  other.replace(other.find("50"), 2, "60");
  auto conflict = client.Post("/v1/casebases/hexapod/behaviors", other, "application/json");
  ExpectError(conflict, 409, "conflict");
  EXPECT_EQ(Body(conflict)["error"]["details"]["field"], "/name");
  auto read = client.Get("/v1/casebases/hexapod/behaviors/pattern");
  ASSERT_EQ(read->status, 200);
  EXPECT_EQ(Body(read)["parameters"]["walking_speed"]["SpeedX"], 50);
  EXPECT_EQ(Body(client.Get("/v1/casebases/hexapod/behaviors"))["behaviors"].size(), 1u);
  ExpectError(client.Get("/v1/casebases/hexapod/behaviors/missing"), 404, "not_found");
  ExpectError(client.Post("/v1/casebases/hexapod/configurations",
                          R"({"name": "c", "merge_type": "wta", "behaviors": {"missing": 1}})",
                          "application/json"),
              422, "unprocessable");
}

TEST(HttpTest, ExperiencesAreDurableIdempotentAndConflictsAre409) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  auto first = client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 45),
                           "application/json");
  ASSERT_EQ(first->status, 201) << first->body;
  json body = Body(first);
  EXPECT_EQ(body["stored"], 1);
  EXPECT_EQ(body["duplicates"], 0);
  ASSERT_EQ(body["evaluations"].size(), 1u);
  EXPECT_EQ(body["evaluations"][0]["n"], 1);
  EXPECT_EQ(body["evaluations"][0]["context"]["slope_x"], 5);
  auto retry = client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 45),
                           "application/json");
  EXPECT_EQ(retry->status, 200);
  EXPECT_EQ(Body(retry)["duplicates"], 1);
  auto conflict = client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 46),
                              "application/json");
  ExpectError(conflict, 409, "conflict");
  EXPECT_EQ(Body(conflict)["error"]["details"]["field"], "/experience_id");
  // In a batch the field is a pointer into the request, as for a 422.
  auto in_batch = client.Post("/v1/casebases/hexapod/experiences",
                              "{\"experiences\": [" + ExperienceJson("e2", 45) + "," +
                                  ExperienceJson("e1", 46) + "]}",
                              "application/json");
  ExpectError(in_batch, 409, "conflict");
  EXPECT_EQ(Body(in_batch)["error"]["details"]["field"], "/experiences/1/experience_id");
  EXPECT_EQ(Body(in_batch)["error"]["details"]["index"], "1");
  EXPECT_EQ(Experiences(server), 1);
}

TEST(HttpTest, BatchesAreAllOrNothing) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  std::string bad = ExperienceJson("b2", 45);
  bad.replace(bad.find("\"epd\""), 5, "\"epx\"");
  std::string batch = "{\"experiences\": [" + ExperienceJson("b0", 40) + "," +
                      ExperienceJson("b1", 41) + "," + bad + "]}";
  auto refused = client.Post("/v1/casebases/hexapod/experiences", batch, "application/json");
  ExpectError(refused, 422, "unprocessable");
  EXPECT_EQ(Body(refused)["error"]["details"]["index"], "2");
  EXPECT_EQ(Experiences(server), 0);
  std::string good = "{\"experiences\": [" + ExperienceJson("b0", 40) + "," +
                     ExperienceJson("b1", 41) + "," + ExperienceJson("b2", 42) + "]}";
  auto stored = client.Post("/v1/casebases/hexapod/experiences", good, "application/json");
  ASSERT_EQ(stored->status, 201) << stored->body;
  EXPECT_EQ(Body(stored)["stored"], 3);
  EXPECT_EQ(Body(stored)["evaluations"].size(), 1u);  // one evaluation touched, listed once
  EXPECT_EQ(Body(stored)["evaluations"][0]["n"], 3);
}

TEST(HttpTest, MalformedBodiesAre400AndChangeNothing) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  ExpectError(client.Post("/v1/casebases/hexapod/experiences", "{not json", "application/json"),
              400, "invalid_argument");
  std::string wrong_type = ExperienceJson("x", 45);
  wrong_type.replace(wrong_type.find("0.73"), 4, "\"a\"");
  ExpectError(client.Post("/v1/casebases/hexapod/experiences", wrong_type, "application/json"),
              400, "invalid_argument");
  std::string deep(100000, '[');
  ExpectError(client.Post("/v1/casebases/hexapod/experiences", deep, "application/json"), 400,
              "invalid_argument");
  std::string overflow = ExperienceJson("x", 45);
  overflow.replace(overflow.find("0.73"), 4, "1e999");
  auto r = client.Post("/v1/casebases/hexapod/experiences", overflow, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(Experiences(server), 0);
}

TEST(HttpTest, InlineConfigurationIsStoredWithTheExperience) {
  TestServer server;
  auto client = server.Client();
  std::string body = ExperienceJson("i1", 45, "inline_walk");
  std::string inline_config =
      std::string(R"({"name": "inline_walk", "merge_type": "wta", "behaviors": {"pattern": 1},
                      "definitions": [)") +
      kPatternJson + "]}";
  body.replace(body.find("\"inline_walk\""), 13, inline_config);
  auto r = client.Post("/v1/casebases/hexapod/experiences", body, "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(client.Get("/v1/casebases/hexapod/configurations/inline_walk")->status, 200);
}

// Waits (polling every 20 ms, up to `limit`) until `condition` holds.
template <typename Condition>
bool WaitFor(std::chrono::milliseconds limit, Condition condition) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// True when the server's writer thread ("bblib-writer") sleeps in clock_nanosleep or nanosleep
// (SYS_clock_nanosleep, SYS_nanosleep: 230 and 35 on x86-64) in 3 samples 20 ms apart: SQLite's busy handler, which sleeps
// between its tries for the library's write lock. Idle, the writer waits on a futex. Linux only
// (/proc/self/task/*/syscall, readable by the process itself).
bool WriterWaitsForTheWriteLock() {
  for (int sample = 0; sample < 3; ++sample) {
    if (sample > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    bool sleeping = false;
    std::error_code error;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", error)) {
      std::ifstream comm(task.path() / "comm"), syscall(task.path() / "syscall");
      std::string name, call;  // empty when the thread ended meanwhile
      std::getline(comm, name);
      std::getline(syscall, call);
      if (name != "bblib-writer") continue;
      sleeping |= call.rfind(std::to_string(SYS_clock_nanosleep) + " ", 0) == 0;
#ifdef SYS_nanosleep
      sleeping |= call.rfind(std::to_string(SYS_nanosleep) + " ", 0) == 0;
#endif
    }
    if (!sleeping) return false;
  }
  return true;
}

// Queries (the snapshot) and reads (read-only connections) never wait for the writer: while
// another connection holds the library's write lock and a posted experience waits for it in the
// writer (its busy handler: observed, not assumed after a pause), queries, health and evaluation
// pages are answered, and the write is still waiting after them. Once the lock is released it
// is stored and answered: the writer never gave up, so it was blocked until after every read,
// and a read that waited for it could not have been answered. No time bound: when the reads
// outlast the writer's 5 s busy timeout (a loaded machine), the write fails with 503 and the
// round is repeated (3 at most); reads that wait for the writer make every round end so.
TEST(HttpTest, QueriesAndReadsDoNotWaitForABlockedWriter) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("w0", 45),
                        "application/json")->status,
            201);
  const char* query =
      R"({"state": {"step_hazard": 0.04, "slope_x": 5, "slope_y": 0, "roughness": 0.1},
          "task": {"velocity_x": {"value": 45, "weight": 1}}})";
  bool conclusive = false;
  for (int round = 1; round <= 3 && !conclusive; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    sqlite3* blocker = nullptr;
    ASSERT_EQ(sqlite3_open_v2(server.db().c_str(), &blocker, SQLITE_OPEN_READWRITE, nullptr),
              SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(blocker, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
    std::atomic<int> posted{0};
    std::thread writer([&] {
      auto c = server.Client();
      c.set_read_timeout(60, 0);
      auto r = c.Post("/v1/casebases/hexapod/experiences",
                      ExperienceJson("w" + std::to_string(round), 46), "application/json");
      posted = r ? r->status : -1;
    });
    const bool waiting = WaitFor(std::chrono::seconds(30), WriterWaitsForTheWriteLock);
    EXPECT_TRUE(waiting) << "the write never waited for the lock in the writer";
    EXPECT_EQ(posted.load(), 0);
    for (int i = 0; i < 5; ++i) {
      auto answer = client.Post("/v1/casebases/hexapod/query", query, "application/json");
      ASSERT_TRUE(answer);
      EXPECT_EQ(answer->status, 200) << answer->body;
    }
    EXPECT_EQ(client.Get("/v1/health")->status, 200);
    EXPECT_EQ(client.Get("/v1/casebases/hexapod/evaluations")->status, 200);
    const int after_reads = posted.load();
    ASSERT_EQ(sqlite3_exec(blocker, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(blocker);
    writer.join();
    if (posted.load() == 503) continue;  // the writer's busy timeout passed during the reads
    EXPECT_EQ(after_reads, 0) << "the write did not wait for the lock";
    EXPECT_EQ(posted.load(), 201);
    conclusive = waiting && after_reads == 0 && posted.load() == 201;
    EXPECT_EQ(Experiences(server), 2);
  }
  EXPECT_TRUE(conclusive) << "in every round the write gave up before the reads were answered";
}

// The rows of `table` as the main database file alone has them (immutable: the WAL is not read):
// what checkpoints have moved there; -1 while the file cannot be read consistently.
int CheckpointedRows(const std::string& db, const std::string& table) {
  sqlite3* handle = nullptr;
  const std::string uri = "file:" + db + "?immutable=1";
  int count = -1;
  if (sqlite3_open_v2(uri.c_str(), &handle, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) ==
      SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(handle, ("SELECT count(*) FROM " + table).c_str(), -1, &stmt,
                           nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      count = sqlite3_column_int(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(handle);
  return count;
}

// The WAL is checkpointed when the writer has been idle (WriteQueueOptions::idle_after), not by
// the commits of a small load: experiences posted and looked for within the idle period are not
// in the main file yet; after the pause they are. The look is conclusive only when the posts and
// the look took less than the idle period (else an idle period may have fitted between them):
// on a loaded machine the round is repeated (5 at most). Every wait is on a condition.
TEST(HttpTest, TheWalIsCheckpointedWhenTheWriterIsIdle) {
  constexpr std::chrono::milliseconds kIdle(1500);
  ServiceOptions service;
  service.queue.idle_after = kIdle;
  TestServer server({}, service);
  Seed(server);
  auto client = server.Client();
  // The seed's idle checkpoint: its behavior reaches the main file.
  ASSERT_TRUE(WaitFor(std::chrono::seconds(30),
                      [&] { return CheckpointedRows(server.db(), "behaviors") >= 1; }));
  int before = CheckpointedRows(server.db(), "experiences");
  ASSERT_GE(before, 0);
  bool conclusive = false;
  for (int round = 0; round < 5 && !conclusive; ++round) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences",
                            ExperienceJson("idle" + std::to_string(3 * round + i), 40 + i),
                            "application/json")
                    ->status,
                201);
    }
    const int during = CheckpointedRows(server.db(), "experiences");
    conclusive = std::chrono::steady_clock::now() - start < kIdle;
    if (conclusive) {
      EXPECT_EQ(during, before) << "committed, still in the WAL";
    }
    int after = -1;
    EXPECT_TRUE(WaitFor(std::chrono::seconds(30), [&] {
      after = CheckpointedRows(server.db(), "experiences");
      return after == before + 3;
    })) << "the idle checkpoint did not come: " << after << " of " << before + 3;
    before = after;
  }
  EXPECT_TRUE(conclusive) << "each round of 3 posts took longer than the idle period";
}

TEST(HttpTest, QueryAnswersFromTheSnapshotAfterEachWrite) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  const char* query = R"({"state": {"step_hazard": 0.04, "slope_x": 5, "slope_y": 0, "roughness": 0.1},
                          "task": {"velocity_x": {"value": 45, "weight": 1}}})";
  auto empty = client.Post("/v1/casebases/hexapod/query", query, "application/json");
  ASSERT_EQ(empty->status, 200) << empty->body;
  EXPECT_TRUE(Body(empty)["choice"].is_null());
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("q1", 45),
                        "application/json")
                ->status,
            201);
  auto answer = client.Post("/v1/casebases/hexapod/query", query, "application/json");
  ASSERT_EQ(answer->status, 200) << answer->body;
  json body = Body(answer);
  EXPECT_EQ(body["choice"]["configuration"], "walk");
  EXPECT_EQ(body["candidates"].size(), 1u);
  ExpectError(client.Post("/v1/casebases/hexapod/query", R"({"state": {"nope": 1}})",
                          "application/json"),
              422, "unprocessable");
}

TEST(HttpTest, EvaluationsStatsExportAndForget) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences",
                          ExperienceJson("s" + std::to_string(i), 40 + i, "walk",
                                         i == 2 ? "op2" : "op1", 5.0 * i),
                          "application/json")
                  ->status,
              201);
  }
  auto evals = client.Get("/v1/casebases/hexapod/evaluations?setup=sim&limit=2");
  ASSERT_EQ(evals->status, 200) << evals->body;
  EXPECT_EQ(Body(evals)["evaluations"].size(), 2u);
  EXPECT_EQ(Body(evals)["next_offset"], 2);
  ExpectError(client.Get("/v1/casebases/hexapod/evaluations?limit=-1"), 400, "invalid_argument");
  auto stats = client.Get("/v1/casebases/hexapod/stats");
  ASSERT_EQ(stats->status, 200);
  EXPECT_EQ(Body(stats)["counts"]["experiences"], 3);
  auto exported = client.Get("/v1/casebases/hexapod/export");
  ASSERT_EQ(exported->status, 200);
  auto forget = client.Delete("/v1/casebases/hexapod/experiences?source=op1");
  ASSERT_EQ(forget->status, 200) << forget->body;
  EXPECT_EQ(Body(forget)["experiences_removed"], 2);
  EXPECT_EQ(Experiences(server), 1);
  ExpectError(client.Delete("/v1/casebases/hexapod/experiences"), 400, "invalid_argument");
  // Importing the export gives the forgotten experiences back, and only once.
  auto imported = client.Post("/v1/casebases/hexapod/import", exported->body, "application/json");
  ASSERT_EQ(imported->status, 200) << imported->body;
  EXPECT_EQ(Experiences(server), 3);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/import", exported->body, "application/json")->status,
            200);
  EXPECT_EQ(Experiences(server), 3);
}

TEST(HttpTest, TokensGuardWritesAndReads) {
  HttpOptions options;
  options.token = "write-secret";
  options.read_token = "read-secret";
  TestServer server(options);
  auto client = server.Client();
  ExpectError(client.Get("/v1/health"), 401, "unauthorized");
  httplib::Headers read = {{"Authorization", "Bearer read-secret"}};
  httplib::Headers write = {{"Authorization", "Bearer write-secret"}};
  httplib::Headers wrong = {{"Authorization", "Bearer nope"}};
  EXPECT_EQ(client.Get("/v1/health", read)->status, 200);
  EXPECT_EQ(client.Get("/v1/health", write)->status, 200);
  ExpectError(client.Get("/v1/health", wrong), 403, "forbidden");
  ExpectError(client.Post("/v1/casebases/hexapod/behaviors", read, kPatternJson, "application/json"),
              403, "forbidden");
  ExpectError(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json"), 401,
              "unauthorized");
  EXPECT_EQ(
      client.Post("/v1/casebases/hexapod/behaviors", write, kPatternJson, "application/json")->status,
      201);
}

TEST(HttpTest, FramingAndHostAreCheckedBeforeTheBody) {
  TestServer server;
  std::string host =
      "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\nConnection: close\r\n";
  std::string chunked = server.Raw("POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
                                   "Transfer-Encoding: chunked\r\nContent-Type: application/json"
                                   "\r\n\r\n5\r\n{\"a\":\r\n0\r\n\r\n");
  EXPECT_NE(chunked.find("HTTP/1.1 411"), std::string::npos) << chunked;
  std::string gzip = server.Raw("POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
                                "Content-Encoding: gzip\r\nContent-Length: 4\r\n\r\nabcd");
  EXPECT_NE(gzip.find("HTTP/1.1 415"), std::string::npos) << gzip;
  std::string big = server.Raw("POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
                               "Content-Length: 999999999\r\n\r\n{}");
  EXPECT_NE(big.find("HTTP/1.1 413"), std::string::npos) << big;
  EXPECT_NE(big.find("too_large"), std::string::npos) << big;
  std::string rebinding = server.Raw("GET /v1/health HTTP/1.1\r\nHost: evil.example:" +
                                     std::to_string(server.port()) +
                                     "\r\nConnection: close\r\n\r\n");
  EXPECT_NE(rebinding.find("HTTP/1.1 403"), std::string::npos) << rebinding;
  std::string local = server.Raw("GET /v1/health HTTP/1.1\r\nHost: localhost:" +
                                 std::to_string(server.port()) + "\r\nConnection: close\r\n\r\n");
  EXPECT_NE(local.find("HTTP/1.1 200"), std::string::npos) << local;
  EXPECT_EQ(local.find("Access-Control-Allow-Origin"), std::string::npos);
  EXPECT_EQ(server.service().Count("hexapod")->behaviors, 0);
}

// A request refused before its body is read (PreRoute: wrong host, route or method, missing or
// wrong token, a read-only server) leaves the body on the connection. The answer must close
// it: kept alive, the server parsed the body, arriving after the answer, as the next request
// (a 400 "malformed request" for a JSON body, seen in ClientAuthTest under load; a body that
// spells a request was answered: request smuggling past the token check).
TEST(HttpTest, ARequestRefusedBeforeItsBodyClosesTheConnection) {
  HttpOptions options;
  options.token = "write-secret";
  TestServer server(options);
  const std::string port = std::to_string(server.port());
  const std::string host = "Host: 127.0.0.1:" + port + "\r\n";
  const std::string smuggled = "GET /v1/casebases HTTP/1.1\r\n" + host + "\r\n";
  struct Case {
    std::string request_line, headers;
    int status;
  };
  const std::vector<Case> cases = {
      {"POST /v1/casebases/hexapod/behaviors", host, 401},  // no token
      {"POST /v1/casebases/hexapod/behaviors", host + "Authorization: Bearer x\r\n", 403},
      {"POST /v1/nowhere", host, 404},
      {"PUT /v1/casebases/hexapod/behaviors", host, 405},
      {"POST /v1/casebases/hexapod/behaviors", "Host: evil.example:" + port + "\r\n", 403},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.request_line + " -> " + std::to_string(c.status));
    RawConnection connection(server.port());
    ASSERT_TRUE(connection.connected());
    connection.Send(c.request_line + " HTTP/1.1\r\n" + c.headers +
                    "Content-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n");
    bool closed = false;
    std::string answer = connection.ReadAnswer(&closed);
    EXPECT_EQ(answer.rfind("HTTP/1.1 " + std::to_string(c.status), 0), 0u) << answer;
    EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
    EXPECT_EQ(answer.find("Keep-Alive"), std::string::npos) << answer;
    EXPECT_NE(answer.find("\"error\""), std::string::npos) << answer;  // the error body, whole
    // The body comes after the answer; it must not be taken for a request.
    connection.Send(smuggled);
    // Closed at once; kept alive, the body's request was answered within milliseconds.
    std::string after = connection.ReadAnswer(&closed, std::chrono::seconds(1));
    EXPECT_EQ(after.find("HTTP/1.1"), std::string::npos) << "the body was answered: " << after;
    EXPECT_TRUE(closed);
  }
  // A refused request without a body keeps its connection: the next request is answered.
  RawConnection connection(server.port());
  ASSERT_TRUE(connection.connected());
  connection.Send("GET /v1/nowhere HTTP/1.1\r\n" + host + "\r\n");
  bool closed = false;
  std::string first = connection.ReadAnswer(&closed);
  EXPECT_EQ(first.rfind("HTTP/1.1 404", 0), 0u) << first;
  EXPECT_EQ(first.find("Connection: close"), std::string::npos) << first;
  connection.Send("GET /v1/health HTTP/1.1\r\n" + host + "\r\n");
  std::string second = connection.ReadAnswer(&closed);
  EXPECT_EQ(second.rfind("HTTP/1.1 200", 0), 0u) << second;
}

// cpp-httplib's own 414 (a request line over 8192 bytes, answered before PreRoute) reads the
// headers but not a body, and kept the connection: a body that spells a request was then
// answered as the next request on it, past every check. It closes the connection now, body or
// not, and is logged and counted as unmatched (not under the worker's previous route).
TEST(HttpTest, CppHttplibsUriTooLongClosesTheConnection) {
  TestServer server;
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::string smuggled = "GET /v1/casebases HTTP/1.1\r\n" + host + "\r\n";
  const std::string long_line = "GET /v1/health?pad=" + std::string(9000, 'a') + " HTTP/1.1\r\n";
  for (const bool with_body : {true, false}) {
    SCOPED_TRACE(with_body ? "with a body" : "without a body");
    ASSERT_EQ(server.Client().Get("/v1/casebases")->status, 200);  // a worker's previous route
    RawConnection connection(server.port());
    ASSERT_TRUE(connection.connected());
    connection.Send(long_line + host +
                    (with_body ? "Content-Length: " + std::to_string(smuggled.size()) + "\r\n"
                               : std::string()) +
                    "\r\n");
    bool closed = false;
    std::string answer = connection.ReadAnswer(&closed);
    EXPECT_EQ(answer.rfind("HTTP/1.1 414", 0), 0u) << answer;
    EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
    EXPECT_EQ(answer.find("Keep-Alive"), std::string::npos) << answer;
    EXPECT_NE(answer.find("\"error\""), std::string::npos) << answer;
    EXPECT_NE(answer.find("X-Content-Type-Options: nosniff"), std::string::npos) << answer;
    // The body, or a next request, after the answer: never answered.
    connection.Send(smuggled);
    std::string after = connection.ReadAnswer(&closed, std::chrono::seconds(2));
    EXPECT_EQ(after.find("HTTP/1.1"), std::string::npos) << "answered after the 414: " << after;
    EXPECT_TRUE(closed);
  }
  // Both 414s under "unmatched" (with no method: the request line was not parsed).
  const std::string metrics = server.Client().Get("/metrics")->body;
  EXPECT_NE(metrics.find("bblib_http_requests_total{route=\"unmatched\",method=\"\","
                         "status=\"414\"} 2\n"),
            std::string::npos)
      << metrics;
}

// A POST without a Content-Length (its body would be read until the connection closes, past
// the 8 MiB cap) is refused with 411 from its headers, at once, and its connection closed; a POST
// whose body is not JSON (what a web page can post cross-site without asking: text/plain, a
// form) is refused with 415. Neither changes the library.
TEST(HttpTest, PostsWithoutALengthOrWithoutJsonAreRefusedBeforeTheirBody) {
  TestServer server;
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::string behavior =
      R"({"name": "p", "type": "parameter", "parameters": {"walking_speed": {"SpeedX": 50}}})";
  {
    RawConnection connection(server.port());
    ASSERT_TRUE(connection.connected());
    connection.Send("POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\n" + host +
                    "Content-Type: application/json\r\n\r\n" + behavior);
    bool closed = false;
    const auto start = std::chrono::steady_clock::now();
    std::string answer = connection.ReadAnswer(&closed);
    EXPECT_EQ(answer.rfind("HTTP/1.1 411", 0), 0u) << answer;
    EXPECT_NE(answer.find("Content-Length"), std::string::npos) << answer;
    // From the headers: not after the 5 s read timeout that reading the body would end in.
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
    connection.ReadAnswer(&closed, std::chrono::seconds(2));
    EXPECT_TRUE(closed);
  }
  struct Case {
    std::string path, type, body;
  };
  const std::vector<Case> cases = {
      {"/v1/casebases/hexapod/behaviors", "text/plain", behavior},
      {"/v1/casebases/hexapod/behaviors", "application/x-www-form-urlencoded", behavior},
      {"/v1/casebases/hexapod/behaviors", "", behavior},
      {"/v1/casebases", "application/x-www-form-urlencoded", R"({"name": "csrf"})"},
      {"/v1/casebases/hexapod/experiences", "text/plain", ExperienceJson("csrf", 40)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path + " as '" + c.type + "'");
    RawConnection connection(server.port());
    ASSERT_TRUE(connection.connected());
    connection.Send("POST " + c.path + " HTTP/1.1\r\n" + host +
                    (c.type.empty() ? "" : "Content-Type: " + c.type + "\r\n") +
                    "Origin: http://evil.example\r\nContent-Length: " +
                    std::to_string(c.body.size()) + "\r\n\r\n" + c.body);
    bool closed = false;
    std::string answer = connection.ReadAnswer(&closed);
    EXPECT_EQ(answer.rfind("HTTP/1.1 415", 0), 0u) << answer;
    EXPECT_NE(answer.find("application/json"), std::string::npos) << answer;
  }
  auto counts = server.service().Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->behaviors, 0);
  EXPECT_EQ(counts->experiences, 0);
  auto casebases = server.Client().Get("/v1/casebases");
  ASSERT_EQ(casebases->status, 200);
  EXPECT_EQ(casebases->body.find("csrf"), std::string::npos);
}

// Error bodies are JSON (valid UTF-8) whatever bytes the request had, and carry no library's
// own text: nlohmann-json's quote of the input ("last read: ...") is cut.
TEST(HttpTest, ErrorBodiesAreValidJsonForAnyBytesAndQuoteNoLibraryText) {
  TestServer server;
  auto client = server.Client();
  for (const char* path : {"/v1/%FF", "/v1/casebases/%FF/behaviors", "/v1/casebases/%C0%AF"}) {
    auto answer = client.Get(path);
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 404) << path;
    EXPECT_TRUE(json::accept(answer->body)) << path << ": " << answer->body;
  }
  for (const std::string& body : {std::string("{\"name\": \"\xff\"}"), std::string("{\"a\": tru,}")}) {
    auto answer = client.Post("/v1/casebases/hexapod/behaviors", body, "application/json");
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 400);
    json parsed;
    ASSERT_NO_THROW(parsed = json::parse(answer->body)) << answer->body;
    const std::string message = parsed["error"]["message"];
    EXPECT_EQ(message.find("last read"), std::string::npos) << message;
    EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;
    EXPECT_EQ(message.rfind("malformed JSON", 0), 0u) << message;
  }
  EXPECT_EQ(server.service().Count("hexapod")->behaviors, 0);
}

// Smaller audit findings: a page of 0 evaluations is refused (its next_offset would be its own
// offset); cpp-httplib's own 400 carries the security headers; CORS headers only when asked
// for, with the preflight after the Host check.
TEST(HttpTest, PagingCppHttplibErrorsAndCorsFollowTheRules) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  ExpectError(client.Get("/v1/casebases/hexapod/evaluations?limit=0"), 400, "invalid_argument");
  EXPECT_EQ(client.Get("/v1/casebases/hexapod/evaluations?limit=1")->status, 200);
  std::string garbage = server.Raw("GARBAGE\r\n\r\n");
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400", 0), 0u) << garbage;
  EXPECT_NE(garbage.find("X-Content-Type-Options: nosniff"), std::string::npos) << garbage;
  EXPECT_NE(garbage.find("\"error\""), std::string::npos) << garbage;

  HttpOptions options;
  options.cors_origin = "http://lab.example";
  TestServer cors(options);
  const std::string port = std::to_string(cors.port());
  std::string preflight = cors.Raw("OPTIONS /v1/casebases/hexapod/query HTTP/1.1\r\nHost: 127.0.0.1:" +
                                   port + "\r\nOrigin: http://lab.example\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(preflight.rfind("HTTP/1.1 204", 0), 0u) << preflight;
  EXPECT_NE(preflight.find("Access-Control-Allow-Origin: http://lab.example"), std::string::npos);
  EXPECT_NE(preflight.find("Access-Control-Allow-Methods: GET, POST, DELETE"), std::string::npos);
  std::string rebound = cors.Raw("OPTIONS /v1/casebases/hexapod/query HTTP/1.1\r\nHost: evil.example:" +
                                 port + "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(rebound.rfind("HTTP/1.1 403", 0), 0u) << rebound;
  auto health = cors.Client().Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->get_header_value("Access-Control-Allow-Origin"), "http://lab.example");
  EXPECT_FALSE(client.Get("/v1/health")->has_header("Access-Control-Allow-Origin"));
}

// A bind that is not loopback needs a token; the refusal comes before any socket is bound.
TEST(HttpTest, ANonLoopbackBindWithoutATokenIsRefused) {
  TestServer server;  // for its service
  HttpOptions options;
  options.host = "0.0.0.0";
  options.port = 0;
  HttpServer refused(&server.service(), nullptr, options);
  auto bound = refused.Bind();
  ASSERT_FALSE(bound.ok());
  EXPECT_EQ(bound.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(bound.status().message().find("--token"), std::string::npos);
}

// The CORS origin is written into answers' headers: one with a control byte (a CR LF would add
// headers to every answer) is refused at the bind (found by the review of session 14: deferred
// answers wrote it as it was).
TEST(HttpTest, ACorsOriginWithAControlByteIsRefused) {
  TestServer server;  // for its service
  const std::vector<std::string> origins = {"http://a.example\r\nX-Injected: 1", "a\tb", "a\x7f"};
  for (const std::string& origin : origins) {
    HttpOptions options;
    options.port = 0;
    options.cors_origin = origin;
    HttpServer refused(&server.service(), nullptr, options);
    auto bound = refused.Bind();
    ASSERT_FALSE(bound.ok()) << origin;
    EXPECT_EQ(bound.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(bound.status().ToString().find("--cors-origin"), std::string::npos)
        << bound.status().ToString();
  }
  HttpOptions fine;
  fine.port = 0;
  fine.cors_origin = "http://lab.example:8080";
  HttpServer bound(&server.service(), nullptr, fine);
  EXPECT_TRUE(bound.Bind().ok());
}

// Range headers are ignored: a refused request's answer (a content provider that closes the
// connection) is its own bytes and no more (cpp-httplib applied the range to the declared
// length: up to ~100 KB of heap went out), and an ordinary answer is whole (200, not 206).
TEST(HttpTest, RangeHeadersAreIgnored) {
  TestServer server;
  const std::string port = std::to_string(server.port());
  RawConnection refused(server.port());
  ASSERT_TRUE(refused.connected());
  refused.Send("POST /v1/nowhere HTTP/1.1\r\nHost: 127.0.0.1:" + port +
               "\r\nRange: bytes=0-99999\r\nContent-Length: 1\r\n\r\n");
  bool closed = false;
  std::string answer = refused.ReadAnswer(&closed);
  EXPECT_EQ(answer.rfind("HTTP/1.1 404", 0), 0u) << answer.substr(0, 200);
  const std::size_t head = answer.find("\r\n\r\n");
  ASSERT_NE(head, std::string::npos);
  const std::string body = answer.substr(head + 4);
  EXPECT_LT(answer.size(), 2000u);
  EXPECT_TRUE(json::accept(body)) << body.substr(0, 200);
  EXPECT_NE(answer.find("Content-Length: " + std::to_string(body.size()) + "\r\n"),
            std::string::npos)
      << answer.substr(0, head);
  std::string more = refused.ReadAnswer(&closed, std::chrono::seconds(2));
  EXPECT_TRUE(more.empty()) << more.size() << " bytes beyond the answer";
  auto client = server.Client();
  auto health = client.Get("/v1/health", {{"Range", "bytes=0-5"}});
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_TRUE(json::accept(health->body)) << health->body;
}

TEST(HttpTest, ReadOnlyServerRefusesWrites) {
  testing::TempDir dir;
  std::string db = dir.File("shared.db");
  {
    TestServer writable({}, {}, db);
    Seed(writable);
  }
  ServiceOptions read_only;
  read_only.read_only = true;
  TestServer server({}, read_only, db);
  auto client = server.Client();
  ExpectError(client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json"), 403,
              "read_only");
  EXPECT_EQ(client.Get("/v1/casebases/hexapod/configurations/walk")->status, 200);
  EXPECT_EQ(Body(client.Get("/v1/casebases/hexapod/behaviors"))["behaviors"].size(), 1u);
}

TEST(HttpTest, MetricsCountRequests) {
  TestServer server;
  auto client = server.Client();
  ASSERT_EQ(client.Get("/v1/health")->status, 200);
  // A request is counted once its response is written: poll (bounded) until it shows.
  std::string text;
  for (int i = 0; i < 100; ++i) {
    auto metrics = client.Get("/metrics");
    ASSERT_EQ(metrics->status, 200);
    text = metrics->body;
    if (text.find("route=\"/v1/health\"") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(text.find("bblib_http_requests_total{route=\"/v1/health\",method=\"GET\","
                      "status=\"200\"} 1"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bblib_http_request_duration_seconds_bucket"), std::string::npos);
}

// Every committed write batch shows in /metrics: its size and its commit duration, counted
// before the write is answered (the commit hook runs first).
TEST(HttpTest, MetricsShowEachCommittedBatchAndItsCommitDuration) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  auto count = [&](const std::string& name) {
    auto metrics = client.Get("/metrics");
    EXPECT_EQ(metrics->status, 200);
    std::size_t at = metrics->body.find("\n" + name + " ");
    return at == std::string::npos ? -1.0 : std::atof(metrics->body.c_str() + at + name.size() + 2);
  };
  const double before = count("bblib_commit_duration_seconds_count");
  ASSERT_GE(before, 1);  // the seed's writes
  EXPECT_EQ(count("bblib_group_commit_batch_size_count"), before);
  for (int i = 0; i < 3; ++i) {
    auto posted = client.Post("/v1/casebases/hexapod/experiences",
                              ExperienceJson("m" + std::to_string(i), 40 + i), "application/json");
    ASSERT_EQ(posted->status, 201) << posted->body;
  }
  EXPECT_EQ(count("bblib_commit_duration_seconds_count"), before + 3);
  EXPECT_EQ(count("bblib_group_commit_batch_size_count"), before + 3);
  EXPECT_GT(count("bblib_commit_duration_seconds_sum"), 0);
}

// /metrics carries the library's counts, equal to /v1/health's, and they follow a write.
TEST(HttpTest, MetricsCarryTheLibraryCountsOfHealth) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  auto check = [&]() -> std::int64_t {
    json counts = Body(client.Get("/v1/health"))["casebases"]["hexapod"];
    auto metrics = client.Get("/metrics");
    EXPECT_EQ(metrics->status, 200);
    EXPECT_NE(metrics->body.find("\nbblib_library_up 1\n"), std::string::npos);
    EXPECT_FALSE(counts.empty());
    if (counts.empty()) return -1;
    for (const auto& [kind, value] : counts.items()) {
      const std::string line = "\nbblib_library_" + kind + "{casebase=\"hexapod\"} " +
                               std::to_string(value.get<std::int64_t>()) + "\n";
      EXPECT_NE(metrics->body.find(line), std::string::npos) << line << metrics->body;
    }
    return counts["experiences"].get<std::int64_t>();
  };
  const std::int64_t before = check();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("g1", 41),
                        "application/json")->status,
            201);
  EXPECT_EQ(check(), before + 1);
}

}  // namespace
}  // namespace bblib
