// Ingest answers from the writer's answer thread (DeferredAnswer, server/http_connection.h;
// docs/server.md "Answers from the answer thread"): the bytes equal the answer cpp-httplib
// writes when the worker waits for the commit (HttpOptions::answer_ingest_after_commit false)
// for every outcome, header and connection rule; pipelined requests are answered in order; a
// client that reads nothing for a while still gets every answer whole and in order. And the
// DeferredAnswer itself on a socket pair: whichever side comes second sends, a full socket
// leaves the rest to the worker, a dead peer fails the answer.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <new>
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

std::string Post(int port, const std::string& path, const std::string& body,
                 const std::string& extra = "") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nContent-Type: application/json\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::string PostExperience(int port, const std::string& body, const std::string& extra = "") {
  return Post(port, "/v1/casebases/hexapod/experiences", body, extra);
}

// Two servers on new libraries, one answering ingest from the answer thread (`first`), one the
// old way (`second`).
struct Pair : testing::ServerPair {
  explicit Pair(HttpOptions http = {})
      : ServerPair(http, [](HttpOptions& o, bool on) { o.answer_ingest_after_commit = on; }) {}
};

// Sends `requests(port)` on one connection to each server of `pair` and expects the same bytes
// back, `n` answers; returns the deferred server's.
std::vector<std::string> ExpectSameAnswers(Pair& pair,
                                           const std::function<std::string(int)>& requests,
                                           std::size_t n, bool expect_close) {
  return testing::ExpectSameAnswers(pair, requests, n, expect_close).answers;
}

TEST(DeferredAnswerHttpTest, EveryOutcomeHasTheBytesOfTheAnswerWrittenAfterWaiting) {
  Pair pair;
  const std::string first = ExperienceJson("e1", 40.0);
  const std::string other = ExperienceJson("e1", 41.0);  // the same id, other content
  const std::string unknown = ExperienceJson("e2", 40.0, "nope");
  const std::string batch = R"({"experiences": [)" + ExperienceJson("e3", 42.0) + "," +
                            ExperienceJson("e1", 40.0) + "]}";
  auto answers = ExpectSameAnswers(
      pair,
      [&](int port) {
        return PostExperience(port, first) + PostExperience(port, first) +
               PostExperience(port, other) + PostExperience(port, unknown) +
               PostExperience(port, batch);
      },
      5, false);
  ASSERT_EQ(answers.size(), 5u);
  EXPECT_EQ(answers[0].rfind("HTTP/1.1 201 Created\r\n", 0), 0u) << answers[0];
  EXPECT_EQ(answers[1].rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << answers[1];  // a duplicate
  EXPECT_EQ(answers[2].rfind("HTTP/1.1 409 Conflict\r\n", 0), 0u) << answers[2];
  EXPECT_EQ(answers[3].rfind("HTTP/1.1 422 ", 0), 0u) << answers[3];
  EXPECT_EQ(answers[4].rfind("HTTP/1.1 201 Created\r\n", 0), 0u) << answers[4];
  EXPECT_NE(answers[0].find("Keep-Alive: timeout=1, max=100\r\n"), std::string::npos);
  EXPECT_NE(answers[0].find("X-Content-Type-Options: nosniff\r\n"), std::string::npos);
  EXPECT_NE(answers[4].find(R"("stored":1)"), std::string::npos) << answers[4];
  EXPECT_NE(answers[4].find(R"("duplicates":1)"), std::string::npos) << answers[4];
}

TEST(DeferredAnswerHttpTest, ConnectionRulesAndCorsHeadersAreThoseOfTheWaitingAnswer) {
  HttpOptions http;
  http.keep_alive_max = 2;
  http.cors_origin = "http://console.example";
  Pair pair(http);
  // The client's "Connection: close": the answer says so and the connection ends after it.
  auto closing = ExpectSameAnswers(
      pair,
      [&](int port) {
        return PostExperience(port, ExperienceJson("c1", 40.0), "Connection: close\r\n");
      },
      1, true);
  ASSERT_EQ(closing.size(), 1u);
  EXPECT_NE(closing[0].find("Connection: close\r\n"), std::string::npos) << closing[0];
  EXPECT_NE(closing[0].find("Access-Control-Allow-Origin: http://console.example\r\n"),
            std::string::npos);
  // keep_alive_max: the second answer of a connection closes it.
  auto last = ExpectSameAnswers(
      pair,
      [&](int port) {
        return PostExperience(port, ExperienceJson("k1", 40.0)) +
               PostExperience(port, ExperienceJson("k2", 40.0));
      },
      2, true);
  ASSERT_EQ(last.size(), 2u);
  EXPECT_NE(last[0].find("Keep-Alive: timeout=1, max=2\r\n"), std::string::npos) << last[0];
  EXPECT_NE(last[1].find("Connection: close\r\n"), std::string::npos) << last[1];
}

// A client that accepts gzip gets what cpp-httplib writes (compressed): such requests are not
// deferred (found by the review of session 13). One that accepts only identity is.
TEST(DeferredAnswerHttpTest, AClientThatAcceptsGzipGetsTheCompressedAnswer) {
  Pair pair;
  auto answers = ExpectSameAnswers(
      pair,
      [&](int port) {
        return PostExperience(port, ExperienceJson("g1", 40.0),
                              "Accept-Encoding: gzip, deflate\r\n");
      },
      1, false);
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_NE(answers[0].find("Content-Encoding: gzip\r\n"), std::string::npos) << answers[0];
  // "identity" (what bblib's C++ client sends) is answered from the answer thread.
  const auto deferred = [] {
    const DeferredAnswerCounters c = DeferredAnswerStats();
    return c.sent_by_maker + c.sent_by_worker + c.left_to_worker + c.failed;
  };
  const long long before = deferred();
  auto plain = ExpectSameAnswers(
      pair,
      [&](int port) {
        return PostExperience(port, ExperienceJson("g2", 40.0), "Accept-Encoding: identity\r\n");
      },
      1, false);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].find("Content-Encoding"), std::string::npos) << plain[0];
  EXPECT_EQ(deferred() - before, 1);  // the deferred server's answer only
}

// The keep-alive time an answer announces starts when the answer is sent, not when its request
// was read: a commit that takes longer than it (here each batch gathers for 1.5 s) does not
// close the connection under the client (found by the review of session 13).
TEST(DeferredAnswerHttpTest, TheKeepAliveTimeStartsWhenTheAnswerIsSent) {
  HttpOptions http;
  http.keep_alive_timeout_s = 1;
  ServiceOptions slow;
  slow.queue.max_wait = std::chrono::milliseconds(1500);
  TestServer server(http, slow);
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson,
                        "application/json")->status, 201);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                        "application/json")->status, 201);
  const int port = server.port();
  const std::string health = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:" +
                             std::to_string(port) + "\r\n\r\n";
  RawConnection connection(port);
  ASSERT_TRUE(connection.Send(PostExperience(port, ExperienceJson("s1", 40.0))));
  auto first = connection.ReadAnswers(1, std::chrono::seconds(5));
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].rfind("HTTP/1.1 201", 0), 0u) << first[0];
  EXPECT_NE(first[0].find("Keep-Alive: timeout=1"), std::string::npos) << first[0];
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // within the announced 1 s
  ASSERT_TRUE(connection.Send(health));
  bool closed = false;
  auto next = connection.ReadAnswers(1, std::chrono::seconds(3), &closed);
  ASSERT_EQ(next.size(), 1u) << (closed ? "the connection was closed" : "no answer");
  EXPECT_EQ(next[0].rfind("HTTP/1.1 200", 0), 0u) << next[0];
}

TEST(DeferredAnswerHttpTest, PipelinedRequestsAreAnsweredInTheirOrder) {
  TestServer server;
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson,
                        "application/json")->status, 201);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                        "application/json")->status, 201);
  RawConnection connection(server.port());
  const int port = server.port();
  const std::string health = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:" +
                             std::to_string(port) + "\r\n\r\n";
  // Two experiences of one evaluation (n 1, then 2), a read, then a duplicate of the first.
  ASSERT_TRUE(connection.Send(PostExperience(port, ExperienceJson("p1", 40.0)) +
                              PostExperience(port, ExperienceJson("p2", 44.0)) + health +
                              PostExperience(port, ExperienceJson("p1", 40.0))));
  auto answers = connection.ReadAnswers(4, std::chrono::seconds(5));
  ASSERT_EQ(answers.size(), 4u);
  EXPECT_EQ(answers[0].rfind("HTTP/1.1 201", 0), 0u) << answers[0];
  EXPECT_NE(answers[0].find(R"("n":1)"), std::string::npos) << answers[0];
  EXPECT_EQ(answers[1].rfind("HTTP/1.1 201", 0), 0u) << answers[1];
  EXPECT_NE(answers[1].find(R"("n":2)"), std::string::npos) << answers[1];
  EXPECT_EQ(answers[2].rfind("HTTP/1.1 200", 0), 0u) << answers[2];
  EXPECT_NE(answers[2].find(R"("experiences":2)"), std::string::npos) << answers[2];
  EXPECT_EQ(answers[3].rfind("HTTP/1.1 200", 0), 0u) << answers[3];
  EXPECT_NE(answers[3].find(R"("duplicates":1)"), std::string::npos) << answers[3];
}

// A client that pipelines many batches and reads nothing for a while: the answers (about 5 MB,
// over what the kernel buffers for a socket) fill its socket, the answer thread leaves what does
// not fit to the worker, and once the client reads, every answer arrives whole and in order
// (the evaluations' n count up one by one).
TEST(DeferredAnswerHttpTest, AClientThatReadsLateGetsEveryAnswerWholeAndInOrder) {
  HttpOptions http;
  http.keep_alive_max = 100000;
  http.log_requests = false;
  TestServer server(http);
  auto client = server.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson,
                        "application/json")->status, 201);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                        "application/json")->status, 201);
  constexpr int kRequests = 320;  // each a batch over 17 evaluations: a 16 KB answer
  RawConnection connection(server.port(), 4096);
  ASSERT_TRUE(connection.connected());
  const auto before = DeferredAnswerStats().left_to_worker;
  std::thread sender([&] {
    std::string all;
    for (int i = 0; i < kRequests; ++i) {
      std::string batch = R"({"experiences": [)";
      for (int b = 0; b < 17; ++b) {  // the 17 bins of slope_x
        if (b > 0) batch += ",";
        batch += ExperienceJson("late" + std::to_string(i) + "-" + std::to_string(b), 40.0,
                                "walk", "op1", -40.0 + 5.0 * b);
      }
      all += PostExperience(server.port(), batch + "]}");
    }
    EXPECT_TRUE(connection.Send(all));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // reads nothing meanwhile
  auto answers = connection.ReadAnswers(kRequests, std::chrono::seconds(60));
  sender.join();
  ASSERT_EQ(answers.size(), static_cast<std::size_t>(kRequests));
  for (int i = 0; i < kRequests; ++i) {
    const std::string& a = answers[static_cast<std::size_t>(i)];
    ASSERT_EQ(a.rfind("HTTP/1.1 201", 0), 0u) << i << ": " << a.substr(0, 200);
    ASSERT_NE(a.find("\"n\":" + std::to_string(i + 1) + ","), std::string::npos) << i;
  }
  EXPECT_GT(DeferredAnswerStats().left_to_worker, before)
      << "no answer met a full socket: the test did not exercise the worker's part";
}

// DeferredAnswer on a socket pair: [0] is the server's end, [1] the client's.
class DeferredAnswerTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds_), 0); }
  void TearDown() override {
    for (int fd : fds_) {
      if (fd >= 0) ::close(fd);
    }
  }
  std::string ReadAll(std::size_t n) {
    std::string out;
    while (out.size() < n) {
      char buffer[65536];
      const ssize_t got = ::recv(fds_[1], buffer, sizeof(buffer), 0);
      if (got <= 0) break;
      out.append(buffer, static_cast<std::size_t>(got));
    }
    return out;
  }
  int fds_[2] = {-1, -1};
};

TEST_F(DeferredAnswerTest, AnAnswerCompleteBeforeTheArmIsSentByTheWorker) {
  DeferredAnswer answer;
  answer.Complete([](bool close) { return std::string(close ? "close" : "keep"); });
  EXPECT_FALSE(answer.Done());  // nothing was sent: the worker has not armed it
  auto bytes = answer.Arm(fds_[0], true);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(*bytes, "close");
  EXPECT_TRUE(answer.Done());
  auto rest = answer.Finish();
  ASSERT_TRUE(rest.has_value());
  EXPECT_TRUE(rest->empty());
}

TEST_F(DeferredAnswerTest, AnAnswerCompleteAfterTheArmIsSentByItsMaker) {
  DeferredAnswer answer;
  EXPECT_FALSE(answer.Arm(fds_[0], false).has_value());
  std::thread maker([&] { answer.Complete([](bool close) { return close ? "c" : "kept alive"; }); });
  auto rest = answer.Finish();  // waits for the maker
  maker.join();
  ASSERT_TRUE(rest.has_value());
  EXPECT_TRUE(rest->empty());
  EXPECT_EQ(ReadAll(10), "kept alive");
}

TEST_F(DeferredAnswerTest, WhatAFullSocketCannotTakeIsLeftToTheWorker) {
  int small = 4096;
  (void)::setsockopt(fds_[0], SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
  const std::string big(1 << 20, 'x');
  DeferredAnswer answer;
  EXPECT_FALSE(answer.Arm(fds_[0], false).has_value());
  answer.Complete([&](bool) { return big; });  // returns at once: it never waits for room
  auto rest = answer.Finish();
  ASSERT_TRUE(rest.has_value());
  ASSERT_FALSE(rest->empty());
  EXPECT_LT(rest->size(), big.size());
  std::thread reader([&] { EXPECT_EQ(ReadAll(big.size()), big); });
  std::size_t sent = 0;  // the worker's part: the rest, with waiting
  while (sent < rest->size()) {
    const ssize_t n = ::send(fds_[0], rest->data() + sent, rest->size() - sent, MSG_NOSIGNAL);
    ASSERT_GT(n, 0);
    sent += static_cast<std::size_t>(n);
  }
  reader.join();
}

TEST_F(DeferredAnswerTest, APeerThatIsGoneFailsTheAnswer) {
  ::close(fds_[1]);
  fds_[1] = -1;
  DeferredAnswer answer;
  EXPECT_FALSE(answer.Arm(fds_[0], false).has_value());
  answer.Complete([](bool) { return std::string("lost"); });
  EXPECT_FALSE(answer.Finish().has_value());
}

TEST_F(DeferredAnswerTest, AnAbandonedAnswerEndsTheConnectionAndACompleteOneStays) {
  DeferredAnswer lost;
  EXPECT_FALSE(lost.Arm(fds_[0], false).has_value());
  std::thread maker([&] { lost.Abandon(); });  // its maker is gone without an answer
  EXPECT_FALSE(lost.Finish().has_value());     // the worker is released, and fails the answer
  maker.join();
  DeferredAnswer kept;
  kept.Complete([](bool) { return std::string("kept"); });
  kept.Abandon();  // too late: the answer is complete
  auto bytes = kept.Arm(fds_[0], false);
  ASSERT_TRUE(bytes.has_value());
  EXPECT_EQ(*bytes, "kept");
}

TEST_F(DeferredAnswerTest, ARendererThatThrowsFailsTheAnswerInsteadOfTheProcess) {
  DeferredAnswer armed;
  EXPECT_FALSE(armed.Arm(fds_[0], false).has_value());
  armed.Complete([](bool) -> std::string { throw std::bad_alloc(); });
  EXPECT_FALSE(armed.Finish().has_value());
  DeferredAnswer early;
  early.Complete([](bool) -> std::string { throw std::bad_alloc(); });
  EXPECT_FALSE(early.Arm(fds_[0], false).has_value());
  EXPECT_FALSE(early.Finish().has_value());
}

}  // namespace
}  // namespace bblib
