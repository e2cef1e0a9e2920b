#include "tests/server/server_fixture.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <utility>

#include "core/check.h"

namespace bblib::testing {

TestServer::TestServer(HttpOptions http, ServiceOptions service, std::string db) {
  db_ = db.empty() ? dir_.File("lib.db") : db;
  service.db = db_;
  auto opened = Service::Open(service, &metrics_);
  BBLIB_CHECK(opened.ok());
  service_ = std::move(opened).value();
  http.host = "127.0.0.1";
  http.port = 0;
  http.log_requests = false;
  http.read_only = service.read_only;
  http_ = std::make_unique<HttpServer>(service_.get(), &metrics_, http);
  auto port = http_->Bind();
  BBLIB_CHECK(port.ok());
  port_ = *port;
  thread_ = std::thread([this] { (void)http_->Serve(); });
  for (int i = 0; i < 500 && !http_->running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  BBLIB_CHECK(http_->running());
}

TestServer::~TestServer() { Shutdown(); }

void TestServer::Shutdown() {
  if (http_) http_->Stop();
  if (thread_.joinable()) thread_.join();
  if (service_) service_->Stop();
}

httplib::Client TestServer::Client() const {
  httplib::Client client("127.0.0.1", port_);
  client.set_read_timeout(10, 0);
  return client;
}

std::string TestServer::Raw(const std::string& request) const {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  BBLIB_CHECK(fd >= 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port_));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  BBLIB_CHECK(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  std::size_t sent = 0;
  while (sent < request.size()) {
    ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  std::string response;
  char buffer[4096];
  while (true) {
    ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return response;
}

std::string BigBehaviorJson(const std::string& name) {
  std::string big = R"({"name": ")" + name + R"(", "type": "parameter", "parameters": {"g": {)";
  for (int p = 0; p < 10000; ++p) {
    big += (p > 0 ? ", \"p" : "\"p") + std::to_string(p) + std::string(480, 'x') + "\": 1";
  }
  return big + "}}}";
}

std::string ExperienceJson(const std::string& id, double velocity_x,
                           const std::string& configuration, const std::string& source,
                           double slope_x) {
  return "{\"experience_id\": \"" + id + "\", \"configuration\": \"" + configuration +
         "\", \"setup\": \"sim\", \"source\": \"" + source +
         "\", \"outcome\": \"ok\", \"state\": {\"step_hazard\": 0.04, \"slope_x\": " +
         std::to_string(slope_x) +
         ", \"slope_y\": -1.0, \"roughness\": 0.12}, \"performance\": {\"velocity_x\": {\"mean\": " +
         std::to_string(velocity_x) +
         ", \"std\": 3.1}, \"velocity_y\": 1, \"turn_rate\": 0, \"body_height\": 250, "
         "\"body_width\": 890, \"ssm\": 140, \"dsa\": 20, \"epd\": 0.73, \"power\": 119, "
         "\"body_vibration\": 4}}";
}

RawConnection::RawConnection(int port, int receive_buffer)
    : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
  if (fd_ >= 0 && receive_buffer > 0) {
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof(receive_buffer));
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  connected_ = fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
}

RawConnection::~RawConnection() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawConnection::Send(const std::string& bytes) {
  return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
         static_cast<ssize_t>(bytes.size());
}

void RawConnection::ShutdownWrites() { (void)::shutdown(fd_, SHUT_WR); }

namespace {

bool Complete(const std::string& answer) {
  std::size_t end = answer.find("\r\n\r\n");
  if (end == std::string::npos) return false;
  std::size_t field = answer.find("Content-Length: ");
  if (field == std::string::npos || field > end) return true;
  std::size_t length = std::stoul(answer.substr(field + 16));
  return answer.size() >= end + 4 + length;
}

}  // namespace

std::string RawConnection::ReadAnswer(bool* closed, std::chrono::milliseconds wait) {
  std::string out;
  *closed = false;
  auto deadline = std::chrono::steady_clock::now() + wait;
  while (!Complete(out)) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    char buffer[4096];
    ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n <= 0) {
      *closed = true;
      break;
    }
    out.append(buffer, static_cast<std::size_t>(n));
  }
  return out;
}

std::vector<std::string> RawConnection::ReadAnswers(std::size_t n, std::chrono::milliseconds wait,
                                                    bool* closed) {
  std::vector<std::string> answers;
  std::string bytes;
  const auto deadline = std::chrono::steady_clock::now() + wait;
  if (closed != nullptr) *closed = false;
  while (answers.size() < n) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    char buffer[65536];
    const ssize_t got = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (got <= 0) {
      if (closed != nullptr) *closed = true;
      break;
    }
    bytes.append(buffer, static_cast<std::size_t>(got));
    // Every whole answer at the front (Complete: the headers and Content-Length bytes).
    while (Complete(bytes)) {
      const std::size_t end = bytes.find("\r\n\r\n");
      const std::size_t field = bytes.find("Content-Length: ");
      const std::size_t length =
          field == std::string::npos || field > end ? 0 : std::stoul(bytes.substr(field + 16));
      answers.push_back(bytes.substr(0, end + 4 + length));
      bytes.erase(0, end + 4 + length);
    }
  }
  return answers;
}

bool RawConnection::ClosedWithin(std::chrono::milliseconds wait) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(wait.count())) <= 0) return false;
  char byte;
  return ::recv(fd_, &byte, 1, 0) <= 0;
}

bool RawConnection::ReadableWithin(std::chrono::milliseconds wait) {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, static_cast<int>(wait.count())) > 0;
}

std::string RawConnection::ReadAnswerHead(std::size_t* body_bytes, bool* closed,
                                          std::chrono::milliseconds wait) {
  std::string head;
  *body_bytes = 0;
  *closed = false;
  std::size_t length = 0;
  bool have_head = false;
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (!have_head || *body_bytes < length) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return "";
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
    char buffer[65536];
    // Before the headers are complete, one byte at a time: nothing of the body is taken as head.
    const ssize_t n = ::recv(fd_, buffer, have_head ? sizeof(buffer) : 1, 0);
    if (n <= 0) {
      *closed = true;
      return "";
    }
    if (have_head) {
      *body_bytes += static_cast<std::size_t>(n);
      continue;
    }
    head.push_back(buffer[0]);
    if (head.size() >= 4 && head.compare(head.size() - 4, 4, "\r\n\r\n") == 0) {
      have_head = true;
      const std::size_t field = head.find("Content-Length: ");
      length = field == std::string::npos ? 0 : std::stoul(head.substr(field + 16));
    }
  }
  return head;
}

std::pair<httplib::Result, std::chrono::steady_clock::duration> TimedGet(const TestServer& server,
                                                                         const std::string& path) {
  auto newcomer = server.Client();
  newcomer.set_read_timeout(10, 0);
  const auto start = std::chrono::steady_clock::now();
  auto response = newcomer.Get(path);
  return {std::move(response), std::chrono::steady_clock::now() - start};
}

void SeedPatternAndWalk(const TestServer& server, const std::string& token) {
  httplib::Client client = server.Client();
  if (!token.empty()) client.set_bearer_token_auth(token);
  auto behavior = client.Post("/v1/casebases/hexapod/behaviors", kPatternJson, "application/json");
  EXPECT_TRUE(behavior && behavior->status == 201);
  auto walk = client.Post("/v1/casebases/hexapod/configurations", kWalkJson, "application/json");
  EXPECT_TRUE(walk && walk->status == 201);
}

ServerPair::ServerPair(HttpOptions http, const std::function<void(HttpOptions&, bool)>& vary,
                       bool seed, ServiceOptions service, const std::array<std::string, 2>& dbs)
    : first(Varied(http, vary, true), service, dbs[0]),
      second(Varied(http, vary, false), service, dbs[1]) {
  if (!seed) return;
  for (const TestServer* s : {&first, &second}) SeedPatternAndWalk(*s, http.token);
}

HttpOptions ServerPair::Varied(HttpOptions http,
                               const std::function<void(HttpOptions&, bool)>& vary, bool first) {
  vary(http, first);
  return http;
}

PairAnswers ExpectSameAnswers(ServerPair& pair, const std::function<std::string(int)>& requests,
                              std::size_t n, bool expect_close,
                              const std::function<long long()>& count) {
  PairAnswers out;
  std::vector<std::string> got[2];
  bool closed[2] = {false, false};
  std::size_t i = 0;
  for (TestServer* s : {&pair.first, &pair.second}) {
    const long long before = count ? count() : 0;
    RawConnection connection(s->port());
    EXPECT_TRUE(connection.connected());
    EXPECT_TRUE(connection.Send(requests(s->port())));
    got[i] = connection.ReadAnswers(n, std::chrono::seconds(5));
    if (expect_close) (void)connection.ReadAnswers(1, std::chrono::seconds(3), &closed[i]);
    out.counted[i] = count ? count() - before : 0;
    ++i;
  }
  EXPECT_EQ(got[0].size(), n);
  EXPECT_EQ(got[0], got[1]);
  if (expect_close) {
    EXPECT_TRUE(closed[0]) << "the first server kept the connection";
    EXPECT_TRUE(closed[1]) << "the second server kept the connection";
  }
  out.answers = std::move(got[0]);
  return out;
}

}  // namespace bblib::testing
