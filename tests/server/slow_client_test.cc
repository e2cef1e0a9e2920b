// Slow clients against the request timeout: a client that drips its request is cut (and so
// cannot hold a worker for good), while a kept-alive connection that idles between requests is
// not. See docs/server.md.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using testing::TestServer;
using testing::TimedGet;

// The idle wait of a kept-alive connection for its next request is not a slow request: with a
// keep-alive timeout (3 s) longer than the request timeout (1 s), a client that sends its next
// request 1.5 s after an answer is answered on the same connection (the watch cut such
// connections after 1 s, before cpp-httplib's own keep-alive timeout). A request that drips
// after the answer is still cut: within the keep-alive timeout plus the request timeout.
TEST(KeepAliveTest, AnIdleKeepAliveConnectionIsNotCutByTheRequestTimeout) {
  HttpOptions options;
  options.threads = 2;
  options.request_timeout_s = 1;
  options.keep_alive_timeout_s = 3;
  TestServer server(options);
  const std::string request =
      "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server.port()) + "\r\n\r\n";
  testing::RawConnection connection(server.port());
  ASSERT_TRUE(connection.connected());
  bool closed = false;
  ASSERT_TRUE(connection.Send(request));
  std::string answer = connection.ReadAnswer(&closed);
  ASSERT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer;
  EXPECT_FALSE(connection.ClosedWithin(std::chrono::milliseconds(1500)));  // idle: not cut
  ASSERT_TRUE(connection.Send(request));
  answer = connection.ReadAnswer(&closed);
  EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer;
  EXPECT_FALSE(closed);
  // A dripped request after this answer: one byte every 100 ms, never complete (80 bytes of a
  // long header line), cut after the 3 s + 1 s the watch allows (its scan adds up to 0.25 s;
  // the answer left the server a little before this loop starts).
  const std::string drip = "GET /v1/health HTTP/1.1\r\nX-Slow: " + std::string(200, 'a');
  const auto start = std::chrono::steady_clock::now();
  bool cut = false;
  for (std::size_t i = 0; i < 80 && !cut; ++i) {  // bounded: 8 s at least
    cut = !connection.Send(drip.substr(i, 1)) ||
          connection.ClosedWithin(std::chrono::milliseconds(100));
  }
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_TRUE(cut);
  EXPECT_GE(took, std::chrono::milliseconds(3500));
}

// Slow clients (slowloris): as many connections as workers, each sending one header byte
// every 100 ms, never finish a request; cpp-httplib's 5 s read timeout is per recv, so they
// would hold every worker for good. With a request timeout of 1 s the watch cuts them, and
// another client is answered.
TEST(KeepAliveTest, ClientsThatDripTheirHeadersAreCutAndOthersAreServed) {
  HttpOptions options;
  options.threads = 2;
  options.request_timeout_s = 1;
  TestServer server(options);
  const std::string request = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1:" +
                              std::to_string(server.port()) + "\r\nX-Slow: " +
                              std::string(200, 'a') + "\r\n\r\n";
  std::atomic<int> cut{0};
  std::vector<std::thread> drippers;
  for (int c = 0; c < 2; ++c) {
    drippers.emplace_back([&] {
      testing::RawConnection connection(server.port());
      if (!connection.connected()) return;
      for (std::size_t i = 0; i < 80 && i < request.size(); ++i) {  // bounded: 8 s at most
        if (!connection.Send(request.substr(i, 1)) ||
            connection.ClosedWithin(std::chrono::milliseconds(100))) {
          cut.fetch_add(1);
          break;
        }
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both hold a worker
  auto [response, waited] = TimedGet(server, "/v1/health");
  for (auto& t : drippers) t.join();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->status, 200);
  EXPECT_LT(waited, std::chrono::seconds(4));
  EXPECT_EQ(cut.load(), 2);
}

}  // namespace
}  // namespace bblib
