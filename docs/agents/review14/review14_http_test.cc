// Review 14 of 3554491: over HTTP, a server reading plain requests itself and one reading every
// request with cpp-httplib (HttpOptions::read_plain_requests), for forms the commit's own tests
// do not send; and the two-Content-Length refusal's connection rule. Built by hand against
// build-review14 (docs/agents/review14/README.md).
#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "server/http_connection.h"
#include "server/http_server.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using testing::ExperienceJson;
using testing::RawConnection;
using testing::TestServer;

struct Pair {
  explicit Pair(HttpOptions http = {}) : plain(With(http, true)), parsed(With(http, false)) {
    for (TestServer* s : {&plain, &parsed}) {
      httplib::Client client = s->Client();
      if (!http.token.empty()) client.set_bearer_token_auth(http.token);
      EXPECT_EQ(client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson,
                            "application/json")->status, 201);
      EXPECT_EQ(client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                            "application/json")->status, 201);
    }
  }
  static HttpOptions With(HttpOptions http, bool plain) {
    http.read_plain_requests = plain;
    return http;
  }
  TestServer plain, parsed;
};

struct Outcome {
  std::vector<std::string> answers;
  bool closed = false;
  long long plain_reads = 0;
};

// Sends `requests(port)` on one connection; reads up to `n` answers, then whether the
// server closes within 2 s.
Outcome Exchange(TestServer& s, const std::function<std::string(int)>& requests, std::size_t n) {
  Outcome out;
  const long long before = PlainRequestsRead();
  RawConnection connection(s.port());
  EXPECT_TRUE(connection.connected());
  EXPECT_TRUE(connection.Send(requests(s.port())));
  out.answers = connection.ReadAnswers(n, std::chrono::seconds(5), &out.closed);
  if (!out.closed) (void)connection.ReadAnswers(1, std::chrono::seconds(2), &out.closed);
  out.plain_reads = PlainRequestsRead() - before;
  return out;
}

std::string Post(int port, const std::string& path, const std::string& body,
                 const std::string& extra = "") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nContent-Type: application/json\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

const std::string kExperiences = "/v1/casebases/hexapod/experiences";
const std::string kQuery = "/v1/casebases/hexapod/query";
const std::string kQueryBody =
    R"({"state": {"step_hazard": 0.04, "slope_x": 3, "slope_y": 0, "roughness": 0.1},
        "task": {"velocity_x": {"value": 45, "weight": 1}}})";

void ExpectSame(Pair& pair, const std::function<std::string(int)>& requests, std::size_t n,
                long long min_plain_reads) {
  Outcome a = Exchange(pair.plain, requests, n);
  Outcome b = Exchange(pair.parsed, requests, n);
  EXPECT_EQ(a.answers.size(), n);
  EXPECT_EQ(a.answers, b.answers);
  EXPECT_EQ(a.closed, b.closed);
  EXPECT_GE(a.plain_reads, min_plain_reads);
  EXPECT_EQ(b.plain_reads, 0);
}

// Finding 1: "Content-Length: 0" then a second length. PreRoute refuses the request (400, two
// lengths) but keeps the connection (no_body looks at the first value only), so the bytes the
// second length frames are read as the next request. Fails on 3554491 (both servers: the
// request has a duplicate, so cpp-httplib parses it on either).
TEST(Review14, TwoLengthsWithTheFirstZeroEndTheConnection) {
  HttpOptions http;
  http.token = "write-token";
  Pair pair(http);
  for (TestServer* s : {&pair.plain, &pair.parsed}) {
    Outcome o = Exchange(
        *s,
        [](int port) {
          const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
          const std::string smuggled =
              "POST " + kExperiences + " HTTP/1.1\r\n" + host +
              "Authorization: Bearer write-token\r\nContent-Type: application/json\r\n"
              "Content-Length: " + std::to_string(ExperienceJson("s1", 40.0).size()) + "\r\n\r\n" +
              ExperienceJson("s1", 40.0);
          return "POST " + kExperiences + " HTTP/1.1\r\n" + host +
                 "Content-Type: application/json\r\nContent-Length: 0\r\n"
                 "Content-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled;
        },
        2);
    ASSERT_FALSE(o.answers.empty());
    EXPECT_EQ(o.answers[0].substr(0, 15), "HTTP/1.1 401 Un") << o.answers[0];
    EXPECT_EQ(o.answers.size(), 1u) << "the body was parsed as a request:\n" << o.answers.back();
    EXPECT_TRUE(o.closed);
    EXPECT_NE(o.answers[0].find("Connection: close\r\n"), std::string::npos) << o.answers[0];
  }
}

// Forms the commit's tests do not send: names in capitals, a length with leading zeros, empty
// bodies, Accept-Encoding without gzip or br, a request of exactly 4096 bytes, and pipelined
// requests over the buffer's 4 KiB (the second goes to cpp-httplib).
TEST(Review14, MoreFormsHaveTheSameBytes) {
  Pair pair;
  ExpectSame(
      pair,
      [](int port) {
        const std::string body = ExperienceJson("u1", 40.0);
        std::string upper = "POST " + kExperiences + " HTTP/1.1\r\nHOST: 127.0.0.1:" +
                            std::to_string(port) +
                            "\r\nCONTENT-TYPE: application/json\r\nCONTENT-LENGTH: 000" +
                            std::to_string(body.size()) + "\r\n\r\n" + body;
        return upper + Post(port, kExperiences, "") + Post(port, kQuery, "") +
               Post(port, kQuery, kQueryBody, "Accept-Encoding: deflate, x-gzi\r\n") +
               Post(port, kQuery, kQueryBody, "accept-encoding: GZIP\r\n") +
               Post(port, kExperiences, ExperienceJson("u2", 40.0),
                    "Accept-Encoding: compress\r\nConnection: keep-alive\r\n");
      },
      6, 6);
  // Exactly 4096 bytes (a User-Agent pads it), then one over.
  for (std::size_t total : {std::size_t{4096}, std::size_t{4097}}) {
    ExpectSame(
        pair,
        [total](int port) {
          std::string r = Post(port, kQuery, kQueryBody, "User-Agent: x\r\n");
          const std::size_t pad = total - r.size();
          return Post(port, kQuery, kQueryBody, "User-Agent: x" + std::string(pad, 'y') + "\r\n");
        },
        1, total == 4096 ? 1 : 0);
  }
  // Pipelined: the second request straddles the first read's 4 KiB.
  ExpectSame(
      pair,
      [](int port) {
        std::string first = Post(port, kQuery, kQueryBody, "User-Agent: " + std::string(3000, 'a') + "\r\n");
        return first + Post(port, kExperiences, ExperienceJson("p1", 40.0)) +
               Post(port, kQuery, kQueryBody);
      },
      3, 1);
}

// keep_alive_max 1 and 0 (both serve one request: "max=1", Connection: close), and ingest
// answered by the worker (answer_ingest_after_commit false).
TEST(Review14, KeepAliveMaxAndWorkerAnswersHaveTheSameBytes) {
  for (int max : {0, 1}) {
    HttpOptions http;
    http.keep_alive_max = max;
    Pair pair(http);
    ExpectSame(
        pair,
        [](int port) {
          return Post(port, kExperiences, ExperienceJson("m1", 40.0)) +
                 Post(port, kQuery, kQueryBody);
        },
        1, 1);
  }
  HttpOptions http;
  http.answer_ingest_after_commit = false;
  Pair pair(http);
  ExpectSame(
      pair,
      [](int port) {
        return Post(port, kExperiences, ExperienceJson("w1", 40.0)) +
               Post(port, kExperiences, ExperienceJson("w1", 41.0)) +
               Post(port, kQuery, kQueryBody, "Connection: close\r\n");
      },
      3, 3);
}

// PoolPressure: with one worker held by connection A and connection B waiting for it, A's next
// answer ends A's connection (PostRoute), for a query (written by the worker) and an ingest
// (deferred: RenderDeferred with close). Same bytes on both servers.
TEST(Review14, PoolPressureClosesTheSameWay) {
  HttpOptions http;
  http.threads = 1;
  Pair pair(http);
  for (const std::string& path : {kQuery, kExperiences}) {
    std::vector<std::string> seconds;
    for (TestServer* s : {&pair.plain, &pair.parsed}) {
      RawConnection a(s->port());
      ASSERT_TRUE(a.Send(Post(s->port(), kQuery, kQueryBody)));
      bool closed = false;
      ASSERT_EQ(a.ReadAnswers(1, std::chrono::seconds(5), &closed).size(), 1u);
      RawConnection b(s->port());  // waits: the one worker is in A's keep-alive wait
      ASSERT_TRUE(b.Send(Post(s->port(), kQuery, kQueryBody)));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      ASSERT_TRUE(a.Send(path == kQuery ? Post(s->port(), kQuery, kQueryBody)
                                        : Post(s->port(), kExperiences, ExperienceJson("q", 40.0))));
      auto second = a.ReadAnswers(1, std::chrono::seconds(5), &closed);
      ASSERT_EQ(second.size(), 1u);
      seconds.push_back(second[0]);
      EXPECT_NE(second[0].find("Connection: close\r\n"), std::string::npos) << second[0];
      EXPECT_EQ(b.ReadAnswers(1, std::chrono::seconds(5), &closed).size(), 1u);
    }
    EXPECT_EQ(seconds[0], seconds[1]);
  }
}

// Finding 3's reach: 3554491's scanner takes form content types (cpp-httplib parses such bodies
// into params or files), but PreRoute refuses both with 415 before any body is read, so the
// answers are the same on both servers (passes on 3554491).
TEST(Review14, FormContentTypesAreRefusedTheSameWay) {
  Pair pair;
  ExpectSame(
      pair,
      [](int port) {
        const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
        return "POST " + kExperiences + " HTTP/1.1\r\n" + host +
               "Content-Type: application/x-www-form-urlencoded\r\nContent-Length: 7\r\n\r\na=1&b=2";
      },
      1, 1);
  ExpectSame(
      pair,
      [](int port) {
        const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
        return "POST " + kQuery + " HTTP/1.1\r\n" + host +
               "Content-Type: multipart/form-data\r\nContent-Length: 7\r\n\r\na=1&b=2";
      },
      1, 1);
}

}  // namespace
}  // namespace bblib
