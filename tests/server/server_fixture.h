// An in-process bblib server on an OS-chosen 127.0.0.1 port over a temporary library, and a
// raw-socket helper for requests cpp-httplib's client will not send (bad framing, bad Host).
#pragma once

#include <httplib.h>

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "server/http_server.h"
#include "server/metrics.h"
#include "server/service.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {

class TestServer {
 public:
  // `db`: the library file (default: a new one in a temporary directory).
  explicit TestServer(HttpOptions http = {}, ServiceOptions service = {}, std::string db = "");
  ~TestServer();

  int port() const { return port_; }
  Service& service() { return *service_; }
  const std::string& db() const { return db_; }
  httplib::Client Client() const;
  // Sends raw bytes and returns what the server sends until it closes the connection (5 s at
  // most): requests should say "Connection: close".
  std::string Raw(const std::string& request) const;
  // Stops the HTTP server and the service (the library is released).
  void Shutdown();

 private:
  TempDir dir_;
  std::string db_;
  Metrics metrics_;
  std::unique_ptr<Service> service_;
  std::unique_ptr<HttpServer> http_;
  std::thread thread_;
  int port_ = 0;
};

// One raw connection to a server on 127.0.0.1 (a client that sends a body after its headers,
// drips its headers, or leaves a request half sent). Closes its socket when destroyed.
class RawConnection {
 public:
  // `receive_buffer` > 0: the socket's SO_RCVBUF (set before connecting), for a client that
  // reads slowly or not at all.
  explicit RawConnection(int port, int receive_buffer = 0);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  bool connected() const { return connected_; }
  // Sends every byte; false when the connection is gone.
  bool Send(const std::string& bytes);
  // Ends the sending side (the server reads the end of the stream; answers still arrive).
  void ShutdownWrites();
  // One answer: its headers and Content-Length bytes of body, or what came before the server
  // closed the connection (`closed`), or before `wait` passed.
  std::string ReadAnswer(bool* closed, std::chrono::milliseconds wait = std::chrono::seconds(5));
  // `n` whole answers (headers and Content-Length bytes of body each) of pipelined requests, or
  // those that came before the server closed the connection (`closed`) or `wait` passed.
  std::vector<std::string> ReadAnswers(std::size_t n, std::chrono::milliseconds wait,
                                       bool* closed = nullptr);
  // True when the server closed the connection within `wait` (or sent something: it must not).
  bool ClosedWithin(std::chrono::milliseconds wait);
  // True when something (bytes or the end) arrived within `wait`; nothing is read.
  bool ReadableWithin(std::chrono::milliseconds wait);
  // One answer of any size: its headers are returned, its body only counted (`body_bytes`, up to
  // its Content-Length); "" unless the headers and the whole body arrived within `wait`.
  std::string ReadAnswerHead(std::size_t* body_bytes, bool* closed,
                             std::chrono::milliseconds wait = std::chrono::seconds(10));

 private:
  int fd_;
  bool connected_ = false;
};

// The parameter behavior "pattern" and the configuration "walk" that uses it, as JSON bodies.
inline constexpr const char* kPatternJson =
    R"({"name": "pattern", "type": "parameter",
        "parameters": {"walking_speed": {"SpeedX": 50, "LengthFactor": 0.5},
                       "posture": {"BodyHeight": 0.25}}})";
inline constexpr const char* kWalkJson =
    R"({"name": "walk", "merge_type": "wta", "behaviors": {"pattern": 1}})";

// A parameter behavior `name` of about 4.9 MB (10 000 parameters with 480-character names): an
// answer large enough that a client that reads nothing keeps its worker in the write.
std::string BigBehaviorJson(const std::string& name = "big");

// A complete hexapod experience body with the given id and velocity.
std::string ExperienceJson(const std::string& id, double velocity_x,
                           const std::string& configuration = "walk",
                           const std::string& source = "op1", double slope_x = 3.0);

// A newcomer's GET of `path` on `server` (a new connection, up to 10 s) and how long its answer
// took.
// Posts the behavior "pattern" and the configuration "walk" (kPatternJson, kWalkJson) with
// `token` (when not empty), expecting 201 for each.
void SeedPatternAndWalk(const TestServer& server, const std::string& token = "");

// Two servers on new libraries that differ in one option, for tests that compare their answers
// byte for byte: `vary(options, true)` for `first`, `vary(options, false)` for `second`.
// `seed`: each gets SeedPatternAndWalk (with http.token). With `dbs`, on those library files
// (seeded before) and with `service`.
struct ServerPair {
  ServerPair(HttpOptions http, const std::function<void(HttpOptions&, bool)>& vary,
             bool seed = true, ServiceOptions service = {},
             const std::array<std::string, 2>& dbs = {});
  static HttpOptions Varied(HttpOptions http, const std::function<void(HttpOptions&, bool)>& vary,
                            bool first);
  TestServer first, second;
};

// What both servers of a pair answered on one connection each (ExpectSameAnswers).
struct PairAnswers {
  std::vector<std::string> answers;  // the first server's
  std::array<long long, 2> counted{};  // how much `count` grew during each server's exchange
};

// Sends `requests(port)` on one connection to each server of `pair` and expects `n` answers
// with the same bytes from both and (`expect_close`) that both ended the connection after them.
PairAnswers ExpectSameAnswers(ServerPair& pair, const std::function<std::string(int)>& requests,
                              std::size_t n, bool expect_close,
                              const std::function<long long()>& count = nullptr);

std::pair<httplib::Result, std::chrono::steady_clock::duration> TimedGet(const TestServer& server,
                                                                         const std::string& path);

}  // namespace bblib::testing
