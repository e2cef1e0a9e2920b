// Review 13 (of 9c03ea7, deferred ingest answers): reproductions. Not part of the build; see
// docs/agents/review13/build.sh (compiled against build-review3's objects and libraries).
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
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
using testing::TestServer;
using Clock = std::chrono::steady_clock;

std::string PostExperience(int port, const std::string& body, const std::string& extra = "") {
  return "POST /v1/casebases/hexapod/experiences HTTP/1.1\r\nHost: 127.0.0.1:" +
         std::to_string(port) + "\r\nContent-Type: application/json\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}
std::string Health(int port) {
  return "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
}

class Socket {
 public:
  explicit Socket(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  ~Socket() { ::close(fd_); }
  bool Send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // One answer (headers + Content-Length body), "" when the peer closed or `wait` passed.
  std::string ReadAnswer(std::chrono::milliseconds wait, bool* closed) {
    *closed = false;
    const auto deadline = Clock::now() + wait;
    while (true) {
      const auto end = buffer_.find("\r\n\r\n");
      if (end != std::string::npos) {
        const auto at = buffer_.find("Content-Length: ");
        if (at != std::string::npos && at < end) {
          const std::size_t total = end + 4 + std::stoul(buffer_.substr(at + 16));
          if (buffer_.size() >= total) {
            std::string answer = buffer_.substr(0, total);
            buffer_.erase(0, total);
            return answer;
          }
        }
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return "";
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) return "";
      char chunk[65536];
      const ssize_t got = ::recv(fd_, chunk, sizeof(chunk), 0);
      if (got <= 0) {
        *closed = true;
        return "";
      }
      buffer_.append(chunk, static_cast<std::size_t>(got));
    }
  }
  bool connected() const { return connected_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

void Seed(TestServer& s) {
  auto client = s.Client();
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson,
                        "application/json")->status, 201);
  ASSERT_EQ(client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                        "application/json")->status, 201);
}

HttpOptions With(HttpOptions http, bool after_commit) {
  http.answer_ingest_after_commit = after_commit;
  return http;
}

// Finding: the keep-alive timeout of a deferred answer runs from the end of the request, not
// from the answer. A commit that takes longer than keep_alive_timeout_s (here forced with the
// queue's max_wait; in production: an import or a large batch ahead in the queue, a slow
// fsync) has its answer say "Keep-Alive: timeout=1" and the connection closed right after it:
// the client's next request on that connection is lost.
TEST(Review13, KeepAliveWindowAfterASlowCommit) {
  ServiceOptions service;
  service.queue.max_wait = std::chrono::milliseconds(1500);  // each batch gathers for 1.5 s
  HttpOptions http;
  http.keep_alive_timeout_s = 1;
  for (bool deferred : {false, true}) {
    TestServer server(With(http, deferred), service);
    Seed(server);
    Socket socket(server.port());
    ASSERT_TRUE(socket.connected());
    const auto start = Clock::now();
    ASSERT_TRUE(socket.Send(PostExperience(server.port(), ExperienceJson("s1", 40.0))));
    bool closed = false;
    const std::string answer = socket.ReadAnswer(std::chrono::seconds(5), &closed);
    const auto took =
        std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
    ASSERT_EQ(answer.rfind("HTTP/1.1 201", 0), 0u) << answer;
    const bool says_keep_alive = answer.find("Keep-Alive: timeout=1") != std::string::npos;
    // The client sends its next request at once, well within the advertised timeout.
    const bool sent = socket.Send(Health(server.port()));
    const std::string next = socket.ReadAnswer(std::chrono::seconds(3), &closed);
    std::printf("deferred=%d answer after %lld ms, says Keep-Alive=%d, next request sent=%d, "
                "next answer: %s\n",
                deferred, static_cast<long long>(took), says_keep_alive, sent,
                next.empty() ? (closed ? "(connection closed)" : "(none)")
                             : next.substr(0, next.find("\r\n")).c_str());
    EXPECT_TRUE(says_keep_alive);
    EXPECT_EQ(next.rfind("HTTP/1.1 200", 0), 0u)
        << "deferred=" << deferred << ": the connection closed right after an answer that "
        << "advertised Keep-Alive: timeout=1";
  }
}

// Finding: cpp-httplib (Debian's 0.11.4 is built with zlib and brotli) compresses a JSON answer
// for a client that sends Accept-Encoding: gzip; RenderDeferred never does.
TEST(Review13, AcceptEncodingGzip) {
  std::string got[2];
  int i = 0;
  for (bool deferred : {false, true}) {
    TestServer server(With(HttpOptions{}, deferred));
    Seed(server);
    Socket socket(server.port());
    ASSERT_TRUE(socket.Send(PostExperience(server.port(), ExperienceJson("g1", 40.0),
                                           "Accept-Encoding: gzip, deflate\r\n")));
    bool closed = false;
    got[i] = socket.ReadAnswer(std::chrono::seconds(5), &closed);
    std::printf("deferred=%d headers:\n%s\n", deferred,
                got[i].substr(0, got[i].find("\r\n\r\n")).c_str());
    ++i;
  }
  EXPECT_EQ(got[0].find("Content-Encoding: gzip") != std::string::npos,
            got[1].find("Content-Encoding: gzip") != std::string::npos);
}

// HTTP/1.0 without Keep-Alive: the same bytes, and both connections close.
TEST(Review13, Http10) {
  std::string got[2];
  bool closed_after[2] = {false, false};
  int i = 0;
  for (bool deferred : {false, true}) {
    TestServer server(With(HttpOptions{}, deferred));
    Seed(server);
    Socket socket(server.port());
    std::string request = PostExperience(server.port(), ExperienceJson("h1", 40.0));
    request.replace(request.find("HTTP/1.1"), 8, "HTTP/1.0");
    ASSERT_TRUE(socket.Send(request));
    bool closed = false;
    got[i] = socket.ReadAnswer(std::chrono::seconds(5), &closed);
    (void)socket.ReadAnswer(std::chrono::seconds(3), &closed_after[i]);
    ++i;
  }
  EXPECT_EQ(got[0], got[1]);
  EXPECT_TRUE(closed_after[0]);
  EXPECT_TRUE(closed_after[1]);
}

// Stop with ingest answers pending on many connections (each commit slow): the stop waits for
// them, they are all answered, and it ends within the commit time plus a little.
TEST(Review13, StopWithPendingDeferredAnswers) {
  ServiceOptions service;
  service.queue.max_wait = std::chrono::milliseconds(400);
  HttpOptions http;
  http.threads = 8;
  TestServer server(http, service);
  Seed(server);
  std::vector<std::unique_ptr<Socket>> sockets;
  for (int c = 0; c < 6; ++c) {
    sockets.push_back(std::make_unique<Socket>(server.port()));
    ASSERT_TRUE(sockets.back()->Send(
        PostExperience(server.port(), ExperienceJson("st" + std::to_string(c), 40.0))));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // all handled, commit pending
  const auto start = Clock::now();
  std::thread stopper([&] { server.Shutdown(); });
  int answered = 0;
  for (auto& s : sockets) {
    bool closed = false;
    if (s->ReadAnswer(std::chrono::seconds(3), &closed).rfind("HTTP/1.1 201", 0) == 0) ++answered;
  }
  stopper.join();
  const auto took =
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
  std::printf("answered %d of 6, stop took %lld ms\n", answered, static_cast<long long>(took));
  EXPECT_EQ(answered, 6);
  EXPECT_LT(took, 2000);
}

}  // namespace
}  // namespace bblib

namespace bblib {
namespace {

// PoolPressure: one worker, a keep-alive ingest client, a second client waiting for the worker:
// the ingest answer closes its connection (as the waiting answer does) and the waiting client
// is served.
TEST(Review13, PoolPressureCloseOfADeferredAnswer) {
  std::string got[2];
  bool closed_after[2] = {false, false};
  std::string waiter_answer[2];
  int i = 0;
  for (bool deferred : {false, true}) {
    HttpOptions http;
    http.threads = 1;
    TestServer server(With(http, deferred));
    Seed(server);
    Socket a(server.port());
    ASSERT_TRUE(a.Send(PostExperience(server.port(), ExperienceJson("pp1", 40.0))));
    bool closed = false;
    ASSERT_EQ(a.ReadAnswer(std::chrono::seconds(5), &closed).rfind("HTTP/1.1 201", 0), 0u);
    Socket b(server.port());
    ASSERT_TRUE(b.Send(Health(server.port())));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // b waits for the one worker
    ASSERT_TRUE(a.Send(PostExperience(server.port(), ExperienceJson("pp2", 40.0))));
    got[i] = a.ReadAnswer(std::chrono::seconds(5), &closed);
    (void)a.ReadAnswer(std::chrono::seconds(3), &closed_after[i]);
    waiter_answer[i] = b.ReadAnswer(std::chrono::seconds(5), &closed);
    ++i;
  }
  std::printf("waiting:\n%s\ndeferred:\n%s\n", got[0].substr(0, got[0].find("\r\n\r\n")).c_str(),
              got[1].substr(0, got[1].find("\r\n\r\n")).c_str());
  EXPECT_EQ(got[0], got[1]);
  EXPECT_TRUE(closed_after[0]);
  EXPECT_TRUE(closed_after[1]);
  EXPECT_EQ(waiter_answer[1].rfind("HTTP/1.1 200", 0), 0u);
}

// Stop while a pipelining client that reads nothing has deferred answers pending (the answer
// thread left the rest of one to the worker): the stop ends within 2 s.
TEST(Review13, StopWithAClientThatReadsNoDeferredAnswer) {
  HttpOptions http;
  http.keep_alive_max = 100000;
  TestServer server(http);
  Seed(server);
  int small = 4096;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(server.port()));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  std::string all;
  for (int r = 0; r < 200; ++r) {
    std::string batch = R"({"experiences": [)";
    for (int b = 0; b < 17; ++b) {
      if (b > 0) batch += ",";
      batch += ExperienceJson("nr" + std::to_string(r) + "-" + std::to_string(b), 40.0, "walk",
                              "op1", -40.0 + 5.0 * b);
    }
    all += PostExperience(server.port(), batch + "]}");
  }
  std::thread sender([&] {
    std::size_t sent = 0;
    while (sent < all.size()) {
      const ssize_t n = ::send(fd, all.data() + sent, all.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<std::size_t>(n);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto before = DeferredAnswerStats();
  const auto start = Clock::now();
  server.Shutdown();
  const auto took =
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
  ::shutdown(fd, SHUT_RDWR);
  sender.join();
  ::close(fd);
  std::printf("stop took %lld ms (left to worker so far: %lld)\n", static_cast<long long>(took),
              before.left_to_worker);
  EXPECT_LT(took, 2000);
}

}  // namespace
}  // namespace bblib

namespace bblib {
namespace {

// The same with a commit shorter than the keep-alive timeout: the idle window after the answer
// is the timeout minus the commit's time (here 1 s - 0.6 s), not the advertised 1 s.
TEST(Review13, KeepAliveWindowShrinksByTheCommitTime) {
  ServiceOptions service;
  service.queue.max_wait = std::chrono::milliseconds(600);
  HttpOptions http;
  http.keep_alive_timeout_s = 1;
  for (bool deferred : {false, true}) {
    TestServer server(With(http, deferred), service);
    Seed(server);
    Socket socket(server.port());
    ASSERT_TRUE(socket.Send(PostExperience(server.port(), ExperienceJson("w1", 40.0))));
    bool closed = false;
    ASSERT_EQ(socket.ReadAnswer(std::chrono::seconds(5), &closed).rfind("HTTP/1.1 201", 0), 0u);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // idle, within timeout=1
    (void)socket.Send(Health(server.port()));
    const std::string next = socket.ReadAnswer(std::chrono::seconds(3), &closed);
    std::printf("deferred=%d next request 500 ms after the answer: %s\n", deferred,
                next.empty() ? (closed ? "(connection closed)" : "(none)")
                             : next.substr(0, next.find("\r\n")).c_str());
    EXPECT_EQ(next.rfind("HTTP/1.1 200", 0), 0u) << "deferred=" << deferred;
  }
}

}  // namespace
}  // namespace bblib
