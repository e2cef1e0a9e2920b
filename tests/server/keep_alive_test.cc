// Connections under load: a burst of clients connecting at once is served without a reset (the
// listen backlog), and keep-alive connections end with "Connection: close" after keep_alive_max
// requests so that a client reconnects instead of failing. See docs/server.md. The request
// timeout (slow and idle clients) is tested in slow_client_test.cc.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <chrono>
#include <latch>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/server_fixture.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::TestServer;
using testing::TimedGet;

// The connections the server (this process) has accepted on `port` and not yet closed: the
// sockets with that local port and a peer.
int AcceptedConnections(int port) {
  int accepted = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    const int fd = std::atoi(entry.path().filename().c_str());
    sockaddr_in local{};
    socklen_t length = sizeof(local);
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) != 0 ||
        local.sin_family != AF_INET || ntohs(local.sin_port) != port) {
      continue;
    }
    sockaddr_in peer{};
    length = sizeof(peer);
    if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &length) == 0) ++accepted;
  }
  return accepted;
}

// Waits (up to 10 s) until the server has accepted `count` connections.
bool AcceptedWithin(int port, int count) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (AcceptedConnections(port) < count) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// The pool's workers name themselves "bblib-http" (for top -H, perf and gdb) when they serve
// their first connection; each connection holds a worker while it is open.
TEST(KeepAliveTest, WorkersAreNamedWhenTheyServe) {
  auto named = [] {
    auto names = testing::ThreadNames();
    return std::count(names.begin(), names.end(), "bblib-http");
  };
  const auto before = named();
  HttpOptions options;
  options.threads = 4;
  TestServer server(options);
  std::vector<httplib::Client> clients;
  for (int c = 0; c < 3; ++c) {
    clients.push_back(server.Client());
    clients.back().set_keep_alive(true);  // the connection, and so its worker, stays open
    auto response = clients.back().Get("/v1/health");
    ASSERT_TRUE(response);
    EXPECT_EQ(response->status, 200);
  }
  EXPECT_EQ(named(), before + 3);
}

// Without the larger backlog of HttpServer::Bind(), cpp-httplib listens with a backlog of 5: of
// 192 connections opened together some overflow the accept queue, and the kernel resets a part
// of those after about 1 s ("transport error Read" on their first request).
TEST(KeepAliveTest, ConnectionBurstIsServedWithoutResets) {
  HttpOptions options;
  options.threads = 8;
  TestServer server(options);
  constexpr int kClients = 192;
  constexpr int kRounds = 3;
  std::mutex mutex;
  int failures = 0;
  std::string first_failure;
  for (int round = 0; round < kRounds; ++round) {
    std::latch go(kClients);
    std::vector<std::thread> threads;
    for (int c = 0; c < kClients; ++c) {
      threads.emplace_back([&] {
        httplib::Client client = server.Client();
        client.set_keep_alive(false);  // one request, then the worker is free
        go.arrive_and_wait();
        auto response = client.Get("/v1/casebases");
        if (response && response->status == 200) return;
        std::lock_guard lock(mutex);
        if (failures++ == 0) {
          first_failure = response ? std::to_string(response->status)
                                   : "transport error " + httplib::to_string(response.error());
        }
      });
    }
    for (auto& thread : threads) thread.join();
  }
  EXPECT_EQ(failures, 0) << "first: " << first_failure;
}

// More than keep_alive_max sequential requests on one keep-alive client: every one is answered,
// and exactly every keep_alive_max-th answer says "Connection: close" (the client then opens a
// new connection rather than sending on the one the server closes).
TEST(KeepAliveTest, KeepAliveMaxEndsWithConnectionClose) {
  HttpOptions options;
  options.keep_alive_max = 5;
  TestServer server(options);
  httplib::Client client = server.Client();
  client.set_keep_alive(true);
  constexpr int kRequests = 23;
  for (int i = 1; i <= kRequests; ++i) {
    auto response = client.Get("/v1/casebases");
    ASSERT_TRUE(response) << "request " << i << ": " << httplib::to_string(response.error());
    EXPECT_EQ(response->status, 200) << "request " << i;
    const bool closes = response->get_header_value("Connection") == "close";
    EXPECT_EQ(closes, i % options.keep_alive_max == 0) << "request " << i;
    if (!closes) {
      EXPECT_NE(response->get_header_value("Keep-Alive").find("max=5"), std::string::npos)
          << "request " << i;
    }
  }
}

// As many keep-alive clients as workers, each sending a request every 50 ms, hold every worker
// (cpp-httplib serves one connection per worker, and none of them is idle for the keep-alive
// timeout). Another client must still be answered promptly: while a connection waits for a
// worker, each answer closes its connection, and the clients that were closed reconnect and get
// every answer. Before, the newcomer waited until a keep-alive client had sent keep_alive_max
// (100) requests, about 5 s here.
TEST(KeepAliveTest, ANewClientIsServedWhileKeepAliveClientsHoldEveryWorker) {
  HttpOptions options;
  options.threads = 2;
  TestServer server(options);
  std::atomic<bool> stop{false};
  std::atomic<int> answered{0}, failed{0};
  std::vector<std::thread> holders;
  for (int c = 0; c < 2; ++c) {
    holders.emplace_back([&] {
      auto client = server.Client();
      client.set_keep_alive(true);
      for (int i = 0; i < 400 && !stop.load(); ++i) {  // bounded: 400 x 50 ms at most
        auto response = client.Get("/v1/health");
        if (response && response->status == 200) {
          answered.fetch_add(1);
        } else {
          failed.fetch_add(1);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both hold a worker
  auto [response, waited] = TimedGet(server, "/v1/casebases");
  stop.store(true);
  for (auto& t : holders) t.join();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->status, 200);
  EXPECT_NE(response->body.find("hexapod"), std::string::npos);
  EXPECT_LT(waited, std::chrono::seconds(2));
  EXPECT_EQ(failed.load(), 0);
  EXPECT_GT(answered.load(), 4);
}

// One newcomer waits for a worker while 4 keep-alive clients hold all 4, and all 4 are answered
// meanwhile: only one of those answers closes its connection (PoolPressure's budget: one close
// per waiting connection); the other clients keep theirs. Before, every answer given while
// anyone waited closed its connection: all 4. The answers are large (about 4.9 MB) and the
// clients do not read them until all 4 have begun, so no worker can move on to the newcomer
// before every answer has chosen to close or not (a small answer is written at once, and the
// newcomer was taken after one or two closes whichever way they were chosen).
TEST(KeepAliveTest, AWaitingClientClosesOneKeepAliveConnectionNotAll) {
  constexpr int kWorkers = 4;
  HttpOptions options;
  options.threads = kWorkers;
  options.keep_alive_timeout_s = 10;  // idle holders are not ended by cpp-httplib meanwhile
  options.write_timeout_s = 60;       // nor the answers waiting for their reader
  options.read_timeout_s = 60;        // nor the requests waiting for their last byte
  // The closed holder reads nothing until every answer began: no stale renewal of its close
  // meanwhile (PoolPressureTest covers that), however slow the machine (ThreadSanitizer).
  options.pool_close_stale_ms = 60'000;
  TestServer server(options);
  const std::string big = testing::BigBehaviorJson();
  auto client = server.Client();
  client.set_read_timeout(60, 0);
  auto stored = client.Post("/v1/casebases/hexapod/behaviors", big, "application/json");
  ASSERT_TRUE(stored);
  ASSERT_EQ(stored->status, 201) << stored->body.substr(0, 300);
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  const std::string request =
      "GET /v1/casebases/hexapod/behaviors/big HTTP/1.1\r\n" + host + "\r\n";
  std::vector<std::unique_ptr<testing::RawConnection>> holders;
  for (int c = 0; c < kWorkers; ++c) {  // each worker waits for the request's last byte
    holders.push_back(std::make_unique<testing::RawConnection>(server.port(), 4096));
    ASSERT_TRUE(holders.back()->connected());
    ASSERT_TRUE(holders.back()->Send(request.substr(0, request.size() - 1)));
  }
  ASSERT_TRUE(AcceptedWithin(server.port(), kWorkers));
  testing::RawConnection newcomer(server.port());
  ASSERT_TRUE(newcomer.connected());
  ASSERT_TRUE(newcomer.Send("GET /v1/health HTTP/1.1\r\n" + host + "\r\n"));
  ASSERT_TRUE(AcceptedWithin(server.port(), kWorkers + 1));
  bool closed = false;
  // Not answered: it waits for a worker.
  ASSERT_EQ(newcomer.ReadAnswer(&closed, std::chrono::milliseconds(200)), "");
  for (auto& holder : holders) ASSERT_TRUE(holder->Send(request.substr(request.size() - 1)));
  // Every answer has begun (its headers are sent after it chose): none has been read yet.
  for (auto& holder : holders) ASSERT_TRUE(holder->ReadableWithin(std::chrono::seconds(60)));
  int closes = 0;
  for (auto& holder : holders) {
    std::size_t body = 0;
    const std::string head = holder->ReadAnswerHead(&body, &closed, std::chrono::seconds(60));
    EXPECT_EQ(head.rfind("HTTP/1.1 200", 0), 0u) << head;
    EXPECT_GT(body, std::size_t{4} << 20);
    closes += head.find("Connection: close") != std::string::npos ? 1 : 0;
  }
  const std::string welcome = newcomer.ReadAnswer(&closed, std::chrono::seconds(10));
  EXPECT_EQ(welcome.rfind("HTTP/1.1 200", 0), 0u) << welcome;
  EXPECT_EQ(closes, 1);
  // The holders that were not closed are still served on their connections.
  int kept = 0;
  for (auto& holder : holders) {
    if (!holder->Send("GET /v1/health HTTP/1.1\r\n" + host + "\r\n")) continue;
    kept += holder->ReadAnswer(&closed).rfind("HTTP/1.1 200", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(kept, kWorkers - closes);
}

// TCP_NODELAY is set on the listening socket; the connections it accepts inherit it (without
// it, cpp-httplib's two writes per answer wait for the peer's delayed ACK: ~40 ms per request).
TEST(KeepAliveTest, AcceptedConnectionsHaveNoDelay) {
  TestServer server;
  auto client = server.Client();
  client.set_keep_alive(true);
  ASSERT_EQ(client.Get("/v1/health")->status, 200);  // the connection is accepted and open
  int accepted = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    int fd = std::atoi(entry.path().filename().c_str());
    sockaddr_in local{};
    socklen_t length = sizeof(local);
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) != 0 ||
        local.sin_family != AF_INET || ntohs(local.sin_port) != server.port()) {
      continue;
    }
    sockaddr_in peer{};
    length = sizeof(peer);
    if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &length) != 0) continue;
    int nodelay = 0;
    length = sizeof(nodelay);
    ASSERT_EQ(::getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &nodelay, &length), 0);
    EXPECT_NE(nodelay, 0) << "fd " << fd;
    ++accepted;
  }
  EXPECT_GE(accepted, 1);
}

}  // namespace
}  // namespace bblib