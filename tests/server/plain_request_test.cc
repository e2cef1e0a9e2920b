// Plain requests read by bblib's connection loop (server/plain_request.h; docs/server.md "Plain
// requests"). The scanner gives the handlers what cpp-httplib's parser gives them, for every
// input it takes (a corpus and 20 000 mutations of it); it leaves every other form to
// cpp-httplib. Over HTTP, two servers, one reading every request with cpp-httplib
// (HttpOptions::read_plain_requests false), answer a corpus of requests with the same bytes:
// every status of the ingest and query routes, the Host, token and read-only refusals, the
// body cap, pipelining and the connection rules.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/header_check.h"
#include "server/http_connection.h"
#include "server/http_server.h"
#include "server/plain_request.h"
#include "tests/server/httplib_reference.h"
#include "tests/server/server_fixture.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::ExperienceJson;
using testing::ParsedRequest;
using testing::ParseWithCppHttplib;
using testing::ParseWithScanner;
using testing::RawConnection;
using testing::TestServer;

std::string Describe(const std::optional<ParsedRequest>& r) {
  if (!r) return "(not parsed)";
  std::string out = r->method + " " + r->target + " [" + r->path + "] " + r->version + "\n";
  for (const auto& [name, value] : r->headers) out += "  " + name + ": " + value + "\n";
  out += "  body " + std::to_string(r->body.size()) + " bytes, consumed " +
         std::to_string(r->consumed);
  return out;
}

bool Same(const ParsedRequest& a, const ParsedRequest& b) {
  return a.method == b.method && a.target == b.target && a.path == b.path &&
         a.version == b.version && a.headers == b.headers && a.params == b.params &&
         a.body == b.body &&
         a.consumed == b.consumed;
}

// Whatever the scanner takes, cpp-httplib parses the same way.
void ExpectAgreement(const std::string& bytes) {
  std::optional<ParsedRequest> ours = ParseWithScanner(bytes);
  if (!ours) return;
  std::optional<ParsedRequest> theirs = ParseWithCppHttplib(bytes);
  ASSERT_TRUE(theirs.has_value()) << "cpp-httplib refuses what the scanner took:\n"
                                  << Describe(ours) << "\ninput: " << ::testing::PrintToString(bytes);
  EXPECT_TRUE(Same(*ours, *theirs)) << "scanner:\n" << Describe(ours) << "\ncpp-httplib:\n"
                                    << Describe(theirs)
                                    << "\ninput: " << ::testing::PrintToString(bytes);
}

const std::string kBody = R"({"experiences": []})";

std::string Request(const std::string& headers, const std::string& body = kBody,
                    const std::string& line = "POST /v1/casebases/hexapod/experiences HTTP/1.1") {
  return line + "\r\n" + headers + "\r\n" + body;
}

std::string Typical() {
  return Request("Host: 127.0.0.1:8080\r\nContent-Type: application/json\r\nContent-Length: " +
                 std::to_string(kBody.size()) + "\r\n");
}

TEST(PlainRequestTest, TakesThePlainFormsAsCppHttplibParsesThem) {
  const std::string length = "Content-Length: " + std::to_string(kBody.size()) + "\r\n";
  const std::vector<std::string> taken = {
      Typical(),
      Request("Host: 127.0.0.1:8080\r\nAccept: application/json\r\nAccept-Encoding: identity\r\n"
              "Authorization: Bearer s3cret-token_1\r\nUser-Agent: cpp-httplib/0.11.4\r\n"
              "Content-Type: application/json\r\nConnection: close\r\n" + length),
      Request("host: localhost\r\ncontent-length: " + std::to_string(kBody.size()) +
              "\r\nCONTENT-TYPE: application/json; charset=utf-8\r\nConnection: keep-alive\r\n"),
      Request(length),  // no Host: PreRoute refuses it, the same way on both paths
      Request("Content-Length: 0\r\n", ""),
      Request("Content-Length: 00" + std::to_string(kBody.size()) + "\r\n"),
      Request(length, kBody, "POST /v1/casebases/my.case-base_2/query HTTP/1.1"),
      Request(length, kBody, "POST / HTTP/1.1"),
      Typical() + Typical(),  // pipelined: the first only
      Typical() + "GET /v1/casebases HTTP/1.1\r\n",
  };
  for (const std::string& bytes : taken) {
    SCOPED_TRACE(bytes);
    std::optional<PlainRequestView> view = ScanPlainRequest(bytes);
    ASSERT_TRUE(view.has_value());
    ExpectAgreement(bytes);
  }
  EXPECT_EQ(ScanPlainRequest(Typical() + Typical())->head_size + kBody.size(), Typical().size());
  EXPECT_TRUE(ScanPlainRequest(Typical())->complete());
  // The body may still be arriving: the loop reads it through the stream.
  const std::string cut = Typical().substr(0, Typical().size() - 5);
  ASSERT_TRUE(ScanPlainRequest(cut).has_value());
  EXPECT_FALSE(ScanPlainRequest(cut)->complete());
  EXPECT_EQ(ScanPlainRequest(cut)->content_length, kBody.size());
  EXPECT_EQ(ScanPlainRequest(cut)->body, kBody.substr(0, kBody.size() - 5));
  EXPECT_TRUE(ScanPlainRequest(taken[1])->close);
  EXPECT_FALSE(ScanPlainRequest(taken[2])->close);
}

TEST(PlainRequestTest, LeavesEveryOtherFormToCppHttplib) {
  const std::string length = "Content-Length: " + std::to_string(kBody.size()) + "\r\n";
  const std::string path = "POST /v1/casebases/hexapod/experiences HTTP/1.1";
  const std::vector<std::string> left = {
      Request(length, kBody, "GET /v1/casebases HTTP/1.1"),
      Request(length, kBody, "post /v1/casebases/hexapod/experiences HTTP/1.1"),
      Request(length, kBody, "POST /v1/casebases/hexapod/experiences HTTP/1.0"),
      Request(length, kBody, "POST /v1/casebases/hex%61pod/experiences HTTP/1.1"),
      Request(length, kBody, "POST /v1/casebases/hexapod/experiences?x=1 HTTP/1.1"),
      Request(length, kBody, "POST /v1/case bases HTTP/1.1"),
      Request(length, kBody, "POST  HTTP/1.1"),
      Request(length, kBody, "POST v1/casebases HTTP/1.1"),
      Request(length, kBody, "POST /" + std::string(kPlainPathMax, 'a') + " HTTP/1.1"),
      Request(length, kBody, path + " "),
      Request("Host:127.0.0.1\r\n" + length),    // no space after the colon
      Request("Host:  127.0.0.1\r\n" + length),  // two
      Request("Host: 127.0.0.1 \r\n" + length),  // trailing space
      Request("Host: \r\n" + length),            // empty value
      Request("Host: a\tb\r\n" + length),        // a tab
      Request("Host: a\r\n b\r\n" + length),     // obsolete line folding
      Request("Host: a\nX-Smuggled: 1\r\n" + length),  // a bare LF
      Request("Host : 127.0.0.1\r\n" + length),
      Request("Host: caf\xc3\xa9\r\n" + length),
      Request("Authorization: Bearer a%20b\r\n" + length),
      Request("X-Request-Id: 7\r\n" + length),
      Request("Transfer-Encoding: chunked\r\n" + length),
      Request("Content-Encoding: gzip\r\n" + length),
      Request("Expect: 100-continue\r\n" + length),
      Request("Range: bytes=0-1\r\n" + length),
      Request("Accept-Encoding: gzip, deflate\r\n" + length),
      Request("Accept-Encoding: br\r\n" + length),
      Request("Connection: Close\r\n" + length),
      Request("Content-Type: multipart/form-data; boundary=x\r\n" + length),
      Request("Content-Type: application/x-www-form-urlencoded\r\n" + length),
      Request("Connection: upgrade\r\n" + length),
      Request(length + length),
      Request("Host: a\r\nhost: b\r\n" + length),
      Request("Content-Length: +19\r\n"),
      Request("Content-Length: 0x13\r\n"),
      Request("Content-Length: 1234567890\r\n"),
      Request("Content-Length: \r\n"),
      Request(""),  // no Content-Length
      path + "\r\n" + length,                              // the headers not all here
      path,
      "",
  };
  for (const std::string& bytes : left) {
    EXPECT_FALSE(ScanPlainRequest(bytes).has_value()) << ::testing::PrintToString(bytes);
  }
  // Each of the known names once: all kPlainHeaderMax of them.
  const std::string all = "Host: a\r\nContent-Type: b\r\nAuthorization: c\r\nConnection: close\r\n"
                          "User-Agent: d\r\nAccept: e\r\nAccept-Encoding: f\r\n" + length;
  ASSERT_TRUE(ScanPlainRequest(Request(all)).has_value());
  EXPECT_EQ(ScanPlainRequest(Request(all))->header_count, kPlainHeaderMax);
  ExpectAgreement(Request(all));
  EXPECT_FALSE(ScanPlainRequest(Request("Accept: x\r\n" + all)).has_value());
}

// Mutations of the corpus (a byte replaced, inserted or removed, a piece repeated): every one
// the scanner takes, cpp-httplib parses the same way. The fuzz target fuzz_plain_request does
// this without bounds.
TEST(PlainRequestTest, EveryMutationTheScannerTakesParsesTheSame) {
  const std::vector<std::string> seeds = {
      Typical(),
      Request("host: localhost\r\nAuthorization: Bearer t\r\nConnection: close\r\nContent-Length: " +
              std::to_string(kBody.size()) + "\r\nAccept-Encoding: identity\r\n"),
      Typical() + Typical()};
  const std::string alphabet = std::string("\r\n :%?/\t\x7f\x80-.0129aAzZ") + '\0';
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  const auto next = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  int taken = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string bytes = seeds[next() % seeds.size()];
    for (int edits = 1 + static_cast<int>(next() % 3); edits > 0; --edits) {
      const std::size_t at = next() % (bytes.size() + 1);
      const char c = alphabet[next() % alphabet.size()];
      switch (next() % 4) {
        case 0: if (at < bytes.size()) bytes[at] = c; break;
        case 1: bytes.insert(at, 1, c); break;
        case 2: if (at < bytes.size()) bytes.erase(at, 1); break;
        default: bytes.insert(at, bytes.substr(at, next() % 24)); break;
      }
    }
    std::optional<PlainRequestView> view = ScanPlainRequest(bytes);
    if (view && view->content_length > (1u << 16)) continue;  // a long body: nothing new
    if (view) {
      ++taken;
      HeaderSectionCheck check;  // what the scanner takes, the connection's check passes
      check.Feed(bytes.data(), view->head_size);
      EXPECT_EQ(check.fault(), nullptr) << ::testing::PrintToString(bytes);
      // The rest of a body that is not all here, as a client would send it.
      if (!view->complete()) bytes.append(view->content_length - view->body.size(), 'x');
    }
    ExpectAgreement(bytes);
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(taken, 1000);  // the mutations reach the scanner's accepting paths
}

// Two servers on new libraries, one reading plain requests itself (`first`), one with
// cpp-httplib only (`second`); see testing::ServerPair for `seed`, `service` and `dbs`.
struct Pair : testing::ServerPair {
  explicit Pair(HttpOptions http = {}, bool seed = true, ServiceOptions service = {},
                const std::array<std::string, 2>& dbs = {})
      : ServerPair(http, [](HttpOptions& o, bool on) { o.read_plain_requests = on; }, seed,
                   service, dbs) {}
};

// Sends `requests(port)` on one connection to each server of `pair`; expects `n` answers with
// the same bytes from both, that the plain server read at least `plain_reads` of them itself
// and the other none, and (`expect_close`) that both ended the connection. Returns the answers.
// (A request whose headers are not all in the connection's 4 KiB buffer goes to cpp-httplib:
// pipelined requests over 4 KiB in all are not all read by the loop.)
std::vector<std::string> ExpectSameAnswers(Pair& pair,
                                           const std::function<std::string(int)>& requests,
                                           std::size_t n, long long plain_reads,
                                           bool expect_close = false) {
  testing::PairAnswers got =
      testing::ExpectSameAnswers(pair, requests, n, expect_close, PlainRequestsRead);
  EXPECT_GE(got.counted[0], plain_reads) << "requests the plain server read itself";
  EXPECT_LE(got.counted[0], static_cast<long long>(n));
  EXPECT_EQ(got.counted[1], 0);
  return got.answers;
}

std::string Post(int port, const std::string& path, const std::string& body,
                 const std::string& extra = "",
                 const std::string& type = "application/json") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nContent-Type: " + type + "\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

const std::string kExperiences = "/v1/casebases/hexapod/experiences";
const std::string kQuery = "/v1/casebases/hexapod/query";
const std::string kQueryBody =
    R"({"state": {"step_hazard": 0.04, "slope_x": 3, "slope_y": 0, "roughness": 0.1},
        "task": {"velocity_x": {"value": 45, "weight": 1}}})";

std::string StatusLine(const std::string& answer) { return answer.substr(0, answer.find("\r\n")); }

TEST(PlainRequestHttpTest, EveryAnswerOfTheIngestAndQueryRoutesHasTheSameBytes) {
  Pair pair;
  const std::string batch = R"({"experiences": [)" + ExperienceJson("e3", 42.0) + "," +
                            ExperienceJson("e1", 40.0) + "]}";
  auto answers = ExpectSameAnswers(
      pair,
      [&](int port) {
        return Post(port, kQuery, kQueryBody) +                             // no case yet
               Post(port, kExperiences, ExperienceJson("e1", 40.0)) +        // 201
               Post(port, kExperiences, ExperienceJson("e1", 40.0)) +        // 200, a duplicate
               Post(port, kExperiences, ExperienceJson("e1", 41.0)) +        // 409
               Post(port, kExperiences, ExperienceJson("e2", 40.0, "nope")) +  // 422 (writer)
               Post(port, kExperiences, batch) +                              // 201, a batch
               Post(port, kExperiences, "{\"experiences\": [") +              // 400, bad JSON
               Post(port, kExperiences, R"({"experiences": [{"x": 1}]})") +   // 422 (decoder)
               Post(port, "/v1/casebases/nope/experiences", ExperienceJson("n1", 40.0)) +
               Post(port, kQuery, kQueryBody) +                                // 200, a choice
               Post(port, kQuery, R"({"state": {"nope": 1}})") +             // 422
               Post(port, kQuery, "[1, 2") +                                  // 400
               Post(port, kQuery, kQueryBody, "Accept-Encoding: identity\r\n") +
               Post(port, kExperiences, ExperienceJson("e4", 40.0),
                    "Accept-Encoding: identity\r\nUser-Agent: bblib-test\r\n"
                    "Accept: application/json\r\nConnection: keep-alive\r\n") +
               Post(port, kExperiences, "{}", "", "text/plain");  // 415, and the end
      },
      15, 12, true);
  ASSERT_EQ(answers.size(), 15u);
  const std::vector<std::string> lines = {
      "HTTP/1.1 200 OK", "HTTP/1.1 201 Created", "HTTP/1.1 200 OK", "HTTP/1.1 409 Conflict",
      "HTTP/1.1 422 Unprocessable Entity", "HTTP/1.1 201 Created", "HTTP/1.1 400 Bad Request",
      "HTTP/1.1 422 Unprocessable Entity", "HTTP/1.1 404 Not Found", "HTTP/1.1 200 OK",
      "HTTP/1.1 422 Unprocessable Entity", "HTTP/1.1 400 Bad Request", "HTTP/1.1 200 OK",
      "HTTP/1.1 201 Created", "HTTP/1.1 415 Unsupported Media Type"};
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(StatusLine(answers[i]), lines[i]) << i;
  EXPECT_NE(answers[9].find(R"("configuration":"walk")"), std::string::npos) << answers[9];
  EXPECT_NE(answers[14].find("Connection: close\r\n"), std::string::npos) << answers[14];
  EXPECT_NE(answers[1].find("Keep-Alive: timeout=1, max=100\r\n"), std::string::npos);
  EXPECT_NE(answers[6].find("X-Content-Type-Options: nosniff\r\n"), std::string::npos);
}

TEST(PlainRequestHttpTest, RefusalsBeforeTheBodyAreTheSameAndEndTheirConnection) {
  HttpOptions http;
  http.token = "write-token";
  http.read_token = "read-token";
  http.body_cap = 600;
  Pair pair(http);
  const std::string write = "Authorization: Bearer write-token\r\n";
  struct Case {
    std::function<std::string(int)> request;
    std::string status;
    long long plain_reads = 1;
  };
  const std::vector<Case> cases = {
      {[&](int port) { return Post(port, kExperiences, ExperienceJson("t1", 40.0)); },
       "HTTP/1.1 401 Unauthorized"},
      {[&](int port) {
         return Post(port, kExperiences, ExperienceJson("t1", 40.0),
                     "Authorization: Bearer read-token\r\n");
       },
       "HTTP/1.1 403 Forbidden"},
      {[&](int port) {
         return Post(port, kExperiences, ExperienceJson("t1", 40.0), write + "Connection: close\r\n");
       },
       "HTTP/1.1 201 Created"},
      {[&](int port) {
         return Post(port, kExperiences, ExperienceJson("t3", 40.0), write + "Content-Length: 1\r\n");
       },
       "HTTP/1.1 400 Bad Request", 0},  // two lengths: cpp-httplib reads it, PreRoute refuses
      {[&](int port) {
         std::string r = Post(port, kExperiences, ExperienceJson("t2", 40.0), write);
         return r.replace(r.find("127.0.0.1:"), 9, "evil.example");  // DNS rebinding
       },
       "HTTP/1.1 403 Forbidden"},
      {[&](int port) { return Post(port, kQuery, std::string(700, ' '), write); },
       "HTTP/1.1 413 Payload Too Large"},
  };
  for (const Case& c : cases) {
    auto answers = ExpectSameAnswers(pair, c.request, 1, c.plain_reads, true);
    ASSERT_EQ(answers.size(), 1u);
    EXPECT_EQ(StatusLine(answers[0]), c.status) << answers[0];
    EXPECT_NE(answers[0].find("Connection: close\r\n"), std::string::npos) << answers[0];
  }
  // A query with the read token keeps its connection.
  auto read = ExpectSameAnswers(
      pair,
      [&](int port) {
        return Post(port, kQuery, kQueryBody, "Authorization: Bearer read-token\r\n") +
               Post(port, kQuery, kQueryBody, write);
      },
      2, 2);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(StatusLine(read[0]), "HTTP/1.1 200 OK");
}

TEST(PlainRequestHttpTest, ReadOnlyCorsAndTheConnectionRulesAreTheSame) {
  testing::TempDir dir;
  const std::array<std::string, 2> dbs = {dir.File("plain.db"), dir.File("parsed.db")};
  for (const std::string& db : dbs) {
    TestServer writable({}, {}, db);
    testing::SeedPatternAndWalk(writable);
  }
  ServiceOptions read_only;
  read_only.read_only = true;
  Pair ro({}, false, read_only, dbs);
  auto refused = ExpectSameAnswers(
      ro, [&](int port) { return Post(port, kExperiences, ExperienceJson("r1", 40.0)); }, 1, 1,
      true);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(StatusLine(refused[0]), "HTTP/1.1 403 Forbidden");

  HttpOptions http;
  http.keep_alive_max = 3;
  http.cors_origin = "http://console.example";
  Pair pair(http);
  // keep_alive_max: the third answer closes the connection; a GET between two posts goes
  // to cpp-httplib on the same connection, and the answers keep their order.
  auto three = ExpectSameAnswers(
      pair,
      [&](int port) {
        return Post(port, kExperiences, ExperienceJson("k1", 40.0)) +
               "GET /v1/casebases HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n" +
               Post(port, kQuery, kQueryBody) + Post(port, kQuery, kQueryBody);
      },
      3, 2, true);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_NE(three[0].find("Keep-Alive: timeout=1, max=3\r\n"), std::string::npos) << three[0];
  EXPECT_NE(three[0].find("Access-Control-Allow-Origin: http://console.example\r\n"),
            std::string::npos);
  EXPECT_EQ(three[1].find("HTTP/1.1 200 OK\r\n"), 0u) << three[1];  // cpp-httplib's
  EXPECT_NE(three[2].find("Connection: close\r\n"), std::string::npos) << three[2];
  // The client's Connection: close.
  auto closing = ExpectSameAnswers(
      pair, [&](int port) { return Post(port, kQuery, kQueryBody, "Connection: close\r\n"); }, 1,
      1, true);
  ASSERT_EQ(closing.size(), 1u);
  EXPECT_NE(closing[0].find("Connection: close\r\n"), std::string::npos) << closing[0];
}

// The body sent 200 ms after the headers (as cpp-httplib's client sends it: headers and body
// in two writes, often two segments): read through the stream after PreRoute, on both paths
// alike. A body cut off by the client's close is a 400 on both; a refusal before the body
// ends the connection without reading it.
TEST(PlainRequestHttpTest, ABodyThatArrivesAfterItsHeadersIsReadAfterTheChecks) {
  HttpOptions http;
  http.token = "write-token";
  Pair pair(http);
  const std::string body = ExperienceJson("late1", 40.0);
  const auto head = [&](int port, const std::string& token, std::size_t length) {
    return "POST " + kExperiences + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
           "\r\nContent-Type: application/json\r\nAuthorization: Bearer " + token +
           "\r\nContent-Length: " + std::to_string(length) + "\r\n\r\n";
  };
  struct Case {
    std::string token;
    std::size_t length;  // declared
    std::string late;    // sent after 200 ms
    bool close_after;    // the client closes its sending side after `late`
    std::string status;
  };
  const std::vector<Case> cases = {
      {"write-token", body.size(), body, false, "HTTP/1.1 201 Created"},
      {"write-token", body.size() + 10, body, true, "HTTP/1.1 400 Bad Request"},
      {"wrong", body.size(), body, false, "HTTP/1.1 403 Forbidden"},
  };
  for (const Case& c : cases) {
    std::string got[2];
    bool closed[2] = {false, false};
    long long reads[2] = {0, 0};
    int i = 0;
    for (TestServer* s : {&pair.first, &pair.second}) {
      const long long before = PlainRequestsRead();
      RawConnection connection(s->port());
      ASSERT_TRUE(connection.connected());
      ASSERT_TRUE(connection.Send(head(s->port(), c.token, c.length)));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      (void)connection.Send(c.late);  // a refused request's connection may be gone
      if (c.close_after) connection.ShutdownWrites();
      got[i] = connection.ReadAnswer(&closed[i]);
      // A refusal's connection ends at once; a kept one only after the keep-alive time (1 s).
      if (!closed[i]) closed[i] = connection.ClosedWithin(std::chrono::milliseconds(500));
      reads[i] = PlainRequestsRead() - before;
      ++i;
    }
    EXPECT_EQ(StatusLine(got[0]), c.status) << got[0];
    EXPECT_EQ(got[0], got[1]);
    EXPECT_EQ(reads[0], 1);
    EXPECT_EQ(reads[1], 0);
    const bool closes = c.status != "HTTP/1.1 201 Created";
    EXPECT_EQ(closed[0], closes) << c.status;
    EXPECT_EQ(closed[1], closes) << c.status;
  }
}

}  // namespace
}  // namespace bblib
