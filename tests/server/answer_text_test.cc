// What the server's answers say about itself: no path of the library, no SQL, no exception text
// (issue 4, docs/answer_text.md). A busy library (another connection holding BEGIN EXCLUSIVE on
// the real file) is a 503 that says what is wrong and to try again, and names neither the
// file nor its directory; the other answers (errors, health, metrics, the dashboard) do not
// either.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/schema.h"
#include "storage/sqlite_connection.h"
#include "storage/store.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using nlohmann::json;
using testing::ExperienceJson;
using testing::kPatternJson;
using testing::kWalkJson;
using testing::TestServer;

// Words that mean internal text reached a client: the library's file, its directory, SQL,
// the engine's names and C++ exception text. (Not "BEGIN" or "COMMIT" alone: /metrics explains
// its commit histogram with them.)
std::vector<std::string> InternalWords(const TestServer& server) {
  const std::filesystem::path db(server.db());
  return {db.parent_path().string(), db.filename().string(), "/tmp", "sqlite", "SQLITE",
          "SELECT ", "INSERT ", "UPDATE ", "BEGIN IMMEDIATE", "PRAGMA", "SAVEPOINT ", "std::",
          "what()", "exception"};
}

// Expects `body` (an answer's whole body) to carry none of InternalWords.
void ExpectNoInternalText(const TestServer& server, const std::string& what,
                          const std::string& body) {
  for (const auto& word : InternalWords(server)) {
    EXPECT_EQ(body.find(word), std::string::npos) << what << " names '" << word << "': " << body;
  }
}

void Seed(TestServer& server) {
  auto client = server.Client();
  ASSERT_EQ(
      client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json")->status,
      201);
  ASSERT_EQ(
      client.Post("/v1/casebases/hexapod/configurations", kWalkJson, "application/json")->status,
      201);
}

std::int64_t Experiences(TestServer& server) {
  auto counts = server.service().Count("hexapod");
  return counts.ok() ? counts->experiences : -1;
}

TEST(AnswerTextTest, ABusyLibraryIsA503ThatNamesNoPathAndSaysTryAgain) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  client.set_read_timeout(60, 0);  // the writer waits for its busy timeout (5 s) first
  sqlite3* blocker = nullptr;
  ASSERT_EQ(sqlite3_open_v2(server.db().c_str(), &blocker, SQLITE_OPEN_READWRITE, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(blocker, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  auto busy = client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 45),
                          "application/json");
  ASSERT_EQ(sqlite3_exec(blocker, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(blocker);

  ASSERT_TRUE(busy);
  ASSERT_EQ(busy->status, 503) << busy->body;
  EXPECT_EQ(busy->get_header_value("Retry-After"), "1");
  json body = json::parse(busy->body);
  EXPECT_EQ(body["error"]["code"], "unavailable") << busy->body;
  const std::string message = body["error"]["message"];
  EXPECT_NE(message.find("the library is busy"), std::string::npos) << message;
  EXPECT_NE(message.find("try again"), std::string::npos) << message;
  ExpectNoInternalText(server, "the 503", busy->body);
  // The refused write changed nothing; once the other writer is gone the same one succeeds.
  EXPECT_EQ(Experiences(server), 0);
  auto again = client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 45),
                           "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 201) << again->body;
  EXPECT_EQ(Experiences(server), 1);
}

TEST(AnswerTextTest, NoAnswerNamesTheLibraryFile) {
  TestServer server;
  Seed(server);
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/experiences", ExperienceJson("e1", 45),
                        "application/json")->status,
            201);
  struct Request {
    std::string method, path, body;
    int status;
  };
  const std::vector<Request> requests = {
      {"GET", "/v1/health", "", 200},
      {"GET", "/metrics", "", 200},
      {"GET", "/", "", 200},
      {"GET", "/v1/casebases", "", 200},
      {"GET", "/v1/casebases/hexapod/evaluations", "", 200},
      {"GET", "/v1/casebases/hexapod/export", "", 200},
      {"GET", "/v1/casebases/nowhere", "", 404},
      {"GET", "/v1/casebases/hexapod/behaviors/nowhere", "", 404},
      {"GET", "/v1/no/such/route", "", 404},
      {"POST", "/v1/casebases/hexapod/behaviors",
       R"({"name": "pattern", "type": "parameter",
           "parameters": {"walking_speed": {"SpeedX": 1}}})",
       409},
      {"POST", "/v1/casebases/hexapod/experiences", ExperienceJson("e1", 46), 409},
      {"POST", "/v1/casebases/hexapod/experiences", "{not json", 400},
      {"POST", "/v1/casebases/hexapod/import", "casebases: [", 400},
  };
  for (const auto& request : requests) {
    SCOPED_TRACE(request.method + " " + request.path);
    auto answer = request.method == "GET"
                      ? client.Get(request.path)
                      : client.Post(request.path, request.body, "application/json");
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, request.status) << answer->body;
    ExpectNoInternalText(server, request.method + " " + request.path, answer->body);
  }
}

TEST(AnswerTextTest, AReadOnlyServerRefusesWritesWithoutAPath) {
  testing::TempDir dir;
  const std::string db = dir.File("lib.db");
  { TestServer writable({}, {}, db); }  // creates the library
  ServiceOptions options;
  options.read_only = true;
  TestServer server({}, options, db);
  auto answer = server.Client().Post("/v1/casebases/hexapod/behaviors", kPatternJson,
                                     "application/json");
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 403) << answer->body;
  ExpectNoInternalText(server, "the refusal", answer->body);
}

// The same at the store: the CLI's store (no OpenOptions::display_name) names the file, as an
// operator wants; the server's names "the library" and no path.
TEST(AnswerTextTest, TheCliStoreNamesTheFileAndTheServerStoreDoesNot) {
  testing::TempDir dir;
  const std::string db = dir.File("lib.db");
  OpenOptions cli;
  cli.busy_timeout_ms = 50;
  OpenOptions served = cli;
  served.display_name = OpenOptions::kServerDisplayName;
  auto cli_store = OpenStore(db, cli);
  ASSERT_TRUE(cli_store.ok()) << cli_store.status().ToString();
  ASSERT_TRUE((*cli_store)->CreateCaseBase(ReferenceHexapodSchema()).ok());
  auto served_store = OpenStore(db, served);
  ASSERT_TRUE(served_store.ok()) << served_store.status().ToString();
  sqlite3* blocker = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &blocker, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(blocker, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  Schema other = ReferenceHexapodSchema();
  other.name = "other";
  Status cli_busy = (*cli_store)->CreateCaseBase(other);
  Status served_busy = (*served_store)->CreateCaseBase(other);
  ASSERT_EQ(sqlite3_exec(blocker, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(blocker);
  EXPECT_EQ(cli_busy.code(), StatusCode::kUnavailable) << cli_busy.ToString();
  EXPECT_NE(cli_busy.message().find(db + " is busy"), std::string::npos) << cli_busy.message();
  EXPECT_EQ(served_busy.code(), StatusCode::kUnavailable) << served_busy.ToString();
  EXPECT_EQ(served_busy.message(),
            "the library is busy (another writer holds it; try again): database is locked");

  // Read-only: the server's read connections refuse writes naming no path either.
  OpenOptions reader = served;
  reader.read_only = true;
  auto read_store = OpenStore(db, reader);
  ASSERT_TRUE(read_store.ok()) << read_store.status().ToString();
  Status refused = (*read_store)->CreateCaseBase(other);
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition) << refused.ToString();
  EXPECT_EQ(refused.message(), "the library is open read-only");
}

// SQLite's own read-only and full answers at a connection named as the server names it: the
// fixed text of the code, no path. FULL through PRAGMA max_page_count (a real file that
// cannot grow), READONLY through a read-only connection.
TEST(AnswerTextTest, ReadOnlyAndFullLibrariesNameNoPath) {
  testing::TempDir dir;
  const std::string db = dir.File("lib.db");
  auto writer = Connection::Open(db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                                 OpenOptions::kServerDisplayName);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  ASSERT_TRUE((*writer)->Exec("CREATE TABLE t (x BLOB)").ok());
  auto pages = (*writer)->QueryInt("PRAGMA page_count");
  ASSERT_TRUE(pages.ok());
  ASSERT_TRUE((*writer)->Exec("PRAGMA max_page_count = " + std::to_string(*pages)).ok());
  Status full = (*writer)->Exec("INSERT INTO t VALUES (zeroblob(100000))");
  EXPECT_EQ(full.code(), StatusCode::kUnavailable) << full.ToString();
  EXPECT_EQ(full.message(), "the library: disk full (database or disk is full)");

  auto reader = Connection::Open(db, SQLITE_OPEN_READONLY, OpenOptions::kServerDisplayName);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  Status read_only = (*reader)->Exec("INSERT INTO t VALUES (1)");
  EXPECT_EQ(read_only.code(), StatusCode::kFailedPrecondition) << read_only.ToString();
  EXPECT_EQ(read_only.message(), "the library is read-only (attempt to write a readonly database)");
  // The CLI's connection names the file.
  auto cli = Connection::Open(db, SQLITE_OPEN_READONLY, db);
  ASSERT_TRUE(cli.ok());
  EXPECT_EQ((*cli)->Exec("INSERT INTO t VALUES (1)").message(),
            db + " is read-only (attempt to write a readonly database)");
}

}  // namespace
}  // namespace bblib
