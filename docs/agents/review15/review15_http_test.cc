// Review 15 of d93891a, 674874e and 02263cd (server). Built by docs/agents/review15/build.sh
// twice: /tmp/r15/review15_http_test (02263cd) and /tmp/r15/review15_http_test_base (0d9c41e's
// http_connection.cc and http_server_requests.cc linked in, the rest of 02263cd).
// - Review15Dump.AnswersOfManyForms writes every answer byte and the close decision of ~35
//   request forms on 5 server configurations to $R15_DUMP; diff the two binaries' dumps.
// - The other cases check the late-body path, CheckHeaderBytes and Receive on 02263cd.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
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
using Ms = std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const std::string kExperiences = "/v1/casebases/hexapod/experiences";
const std::string kQuery = "/v1/casebases/hexapod/query";
const std::string kQueryBody =
    R"({"state": {"step_hazard": 0.04, "slope_x": 3, "slope_y": 0, "roughness": 0.1},
        "task": {"velocity_x": {"value": 45, "weight": 1}}})";

// A raw client: segments with pauses, then everything the server sends until it closes or is
// silent for `idle`.
struct Raw {
  int fd = -1;
  explicit Raw(int port) {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ~Raw() {
    if (fd >= 0) ::close(fd);
  }
  bool Send(const std::string& b) {
    std::size_t sent = 0;
    while (sent < b.size()) {
      const ssize_t n = ::send(fd, b.data() + sent, b.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  void ShutdownWrites() { ::shutdown(fd, SHUT_WR); }
  // Reads until the end of the stream (closed = true) or `idle` without bytes.
  std::string ReadAll(bool* closed, Ms idle = Ms(400), Ms cap = Ms(8000)) {
    std::string out;
    *closed = false;
    const auto end = Clock::now() + cap;
    while (Clock::now() < end) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(idle.count())) <= 0) break;
      char buf[65536];
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) {
        *closed = true;
        break;
      }
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
};

std::string Hex(const std::string& s) {
  unsigned long long h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  char b[32];
  std::snprintf(b, sizeof(b), "%016llx", h);
  return b;
}

// Heads in full (CR LF shown), long bodies by size and hash.
std::string Show(const std::string& bytes) {
  std::string out;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t head_end = bytes.find("\r\n\r\n", pos);
    if (head_end == std::string::npos || bytes.compare(pos, 5, "HTTP/") != 0) {
      out += "  <raw " + std::to_string(bytes.size() - pos) + " bytes " + Hex(bytes.substr(pos)) +
             ">\n";
      break;
    }
    const std::string head = bytes.substr(pos, head_end - pos);
    std::size_t length = 0;
    const std::size_t cl = head.find("Content-Length: ");
    if (cl != std::string::npos) length = std::strtoul(head.c_str() + cl + 16, nullptr, 10);
    if (head.rfind("HTTP/1.1 100", 0) == 0) length = 0;
    std::size_t line = 0;
    while (line <= head.size()) {
      const std::size_t e = std::min(head.find("\r\n", line), head.size());
      out += "  " + head.substr(line, e - line) + "\n";
      line = e + 2;
    }
    pos = head_end + 4;
    const std::string body = bytes.substr(pos, std::min(length, bytes.size() - pos));
    if (body.size() <= 400) {
      out += "  | " + body + "\n";
    } else {
      out += "  | <" + std::to_string(body.size()) + " bytes " + Hex(body) + ">\n";
    }
    pos += body.size();
  }
  return out;
}

std::string Host(int port) { return "Host: 127.0.0.1:" + std::to_string(port) + "\r\n"; }
std::string PostHead(int port, const std::string& path, std::size_t length,
                     const std::string& extra = "") {
  return "POST " + path + " HTTP/1.1\r\n" + Host(port) + "Content-Type: application/json\r\n" +
         extra + "Content-Length: " + std::to_string(length) + "\r\n\r\n";
}

void Seed(TestServer& s, const std::string& token) {
  httplib::Client client = s.Client();
  if (!token.empty()) client.set_bearer_token_auth(token);
  (void)client.Post("/v1/casebases/hexapod/behaviors", testing::kPatternJson, "application/json");
  (void)client.Post("/v1/casebases/hexapod/configurations", testing::kWalkJson,
                    "application/json");
}

// One case: segments (a pause of `pause` before each after the first), then the client's
// write side shut when `shut`.
struct Case {
  std::string name;
  std::function<std::vector<std::string>(int port, const std::string& auth)> segments;
  bool shut = false;
  Ms pause{150};
};

TEST(Review15Dump, AnswersOfManyForms) {
  const char* path = std::getenv("R15_DUMP");
  FILE* dump = path != nullptr ? std::fopen(path, "w") : stdout;
  ASSERT_NE(dump, nullptr);
  struct Config {
    std::string name;
    HttpOptions http;
  };
  std::vector<Config> configs(5);
  configs[0].name = "default";
  configs[1].name = "plain-off";
  configs[1].http.read_plain_requests = false;
  configs[2].name = "cors+token";
  configs[2].http.cors_origin = "https://ui.example";
  configs[2].http.token = "tok";
  configs[3].name = "not-deferred";
  configs[3].http.answer_ingest_after_commit = false;
  configs[4].name = "keep-alive-max-1";
  configs[4].http.keep_alive_max = 1;
  const auto one = [](std::string s) { return std::vector<std::string>{std::move(s)}; };
  const auto get = [](int port, const std::string& target, const std::string& extra = "") {
    return "GET " + target + " HTTP/1.1\r\n" + Host(port) + extra + "\r\n";
  };
  int id = 0;
  const auto exp = [&id] { return ExperienceJson("d" + std::to_string(++id), 40.0); };
  std::vector<Case> cases = {
      {"GET /", [&](int p, const std::string&) { return one(get(p, "/")); }},
      {"GET /dashboard.js", [&](int p, const std::string&) { return one(get(p, "/dashboard.js")); }},
      {"GET /dashboard.css", [&](int p, const std::string&) { return one(get(p, "/dashboard.css")); }},
      {"GET plot", [&](int p, const std::string&) {
         return one(get(p, "/v1/casebases/hexapod/plots/nosuch")); }},
      {"HEAD /", [&](int p, const std::string&) { return one("HEAD / HTTP/1.1\r\n" + Host(p) + "\r\n"); }},
      {"GET /v1/casebases", [&](int p, const std::string& a) { return one(get(p, "/v1/casebases", a)); }},
      {"GET /v1/health", [&](int p, const std::string& a) { return one(get(p, "/v1/health", a)); }},
      {"GET /nope", [&](int p, const std::string&) { return one(get(p, "/nope")); }},
      {"PUT /v1/casebases (405)", [&](int p, const std::string&) {
         return one("PUT /v1/casebases HTTP/1.1\r\n" + Host(p) + "Content-Length: 0\r\n\r\n"); }},
      {"DELETE /dashboard.js (405)", [&](int p, const std::string&) {
         return one("DELETE /dashboard.js HTTP/1.1\r\n" + Host(p) + "\r\n"); }},
      {"OPTIONS preflight", [&](int p, const std::string&) {
         return one("OPTIONS " + kExperiences + " HTTP/1.1\r\n" + Host(p) +
                    "Origin: https://ui.example\r\nAccess-Control-Request-Method: POST\r\n\r\n"); }},
      {"garbage request line (400)", [&](int, const std::string&) { return one("GARBAGE\r\n\r\n"); }},
      {"long target (414)", [&](int p, const std::string&) {
         return one(get(p, "/" + std::string(9000, 'a'))); }},
      {"bad Range on / (416)", [&](int p, const std::string&) { return one(get(p, "/", "Range: bytes=x\r\n")); }},
      {"Range on /v1/casebases", [&](int p, const std::string& a) {
         return one(get(p, "/v1/casebases", a + "Range: bytes=0-3\r\n")); }},
      {"POST experience", [&](int p, const std::string& a) {
         const std::string b = exp(); return one(PostHead(p, kExperiences, b.size(), a) + b); }},
      {"POST experience identity", [&](int p, const std::string& a) {
         const std::string b = exp();
         return one(PostHead(p, kExperiences, b.size(), a + "Accept-Encoding: identity\r\n") + b); }},
      {"POST experience gzip", [&](int p, const std::string& a) {
         const std::string b = exp();
         return one(PostHead(p, kExperiences, b.size(), a + "Accept-Encoding: gzip\r\n") + b); }},
      {"POST query", [&](int p, const std::string& a) {
         return one(PostHead(p, kQuery, kQueryBody.size(), a) + kQueryBody); }},
      {"POST experience late body", [&](int p, const std::string& a) {
         const std::string b = exp();
         return std::vector<std::string>{PostHead(p, kExperiences, b.size(), a), b}; }},
      {"POST query late body in 3 parts", [&](int p, const std::string& a) {
         return std::vector<std::string>{PostHead(p, kQuery, kQueryBody.size(), a),
                                         kQueryBody.substr(0, 10), kQueryBody.substr(10)}; }},
      {"POST experience body cut (client shuts)", [&](int p, const std::string& a) {
         const std::string b = exp();
         return std::vector<std::string>{PostHead(p, kExperiences, b.size() + 9, a), b}; }, true},
      {"POST experience bad token", [&](int p, const std::string&) {
         const std::string b = exp();
         return one(PostHead(p, kExperiences, b.size(), "Authorization: Bearer wrong\r\n") + b); }},
      {"GET bad Host (403)", [&](int, const std::string&) {
         return one("GET /v1/casebases HTTP/1.1\r\nHost: evil.example\r\n\r\n"); }},
      {"GET / Connection: close", [&](int p, const std::string&) { return one(get(p, "/", "Connection: close\r\n")); }},
      {"POST over the cap (413)", [&](int p, const std::string& a) {
         return one(PostHead(p, kExperiences, 99999999, a)); }},
      {"POST experience Expect 100-continue", [&](int p, const std::string& a) {
         const std::string b = exp();
         return std::vector<std::string>{PostHead(p, kExperiences, b.size(), a + "Expect: 100-continue\r\n"), b}; }},
      {"GET with a body (400)", [&](int p, const std::string& a) {
         return one(get(p, "/v1/casebases", a + "Content-Length: 5\r\n") + "12345"); }},
      {"HTTP/1.0 GET", [&](int p, const std::string& a) {
         return one("GET /v1/casebases HTTP/1.0\r\n" + Host(p) + a + "\r\n"); }},
      {"the same experience twice (201, then 200)", [&](int p, const std::string& a) {
         const std::string b = ExperienceJson("dup", 40.0);
         const std::string r = PostHead(p, kExperiences, b.size(), a) + b;
         return std::vector<std::string>{r, r}; }},
      {"pipelined three", [&](int p, const std::string& a) {
         const std::string b = exp();
         return one(PostHead(p, kExperiences, b.size(), a) + b + get(p, "/") +
                    PostHead(p, kQuery, kQueryBody.size(), a) + kQueryBody); }},
      {"POST experience invalid JSON", [&](int p, const std::string& a) {
         return one(PostHead(p, kExperiences, 5, a) + "{nope"); }},
      {"POST experience wrong content type", [&](int p, const std::string& a) {
         return one("POST " + kExperiences + " HTTP/1.1\r\n" + Host(p) + a +
                    "Content-Type: text/plain\r\nContent-Length: 2\r\n\r\n{}"); }},
      {"no colon (674874e refuses)", [&](int p, const std::string& a) {
         return one(get(p, "/v1/casebases", a + "X-Nothing\r\n")); }},
      {"two lengths, first 0 (674874e closes)", [&](int p, const std::string& a) {
         return std::vector<std::string>{get(p, "/nope", a + "Content-Length: 0\r\nContent-Length: 5\r\n"), "12345"}; }},
      {"request line bare LF", [&](int p, const std::string&) {
         return one("GET /v1/health HTTP/1.1\n" + Host(p) + "\r\n"); }},
      {"percent-encoded length on POST", [&](int p, const std::string& a) {
         return one(PostHead(p, kQuery, 0, a).replace(PostHead(p, kQuery, 0, a).find("Length: 0"), 9,
                    "Length: " + std::to_string(kQueryBody.size()).insert(1, "%3")) ); }},
  };
  // The percent case above needs the body too (built here so that its head stays readable).
  cases.back().segments = [&](int p, const std::string& a) {
    std::string len = std::to_string(kQueryBody.size());
    std::string enc = len.substr(0, 1) + "%3" + len.substr(1, 1) + len.substr(2);
    std::string head = "POST " + kQuery + " HTTP/1.1\r\n" + Host(p) + a +
                       "Content-Type: application/json\r\nContent-Length: " + enc + "\r\n\r\n";
    return one(head + kQueryBody);
  };
  for (Config& config : configs) {
    TestServer server(config.http);
    const std::string auth =
        config.http.token.empty() ? "" : "Authorization: Bearer " + config.http.token + "\r\n";
    Seed(server, config.http.token);
    id = 0;
    for (const Case& c : cases) {
      Raw raw(server.port());
      ASSERT_GE(raw.fd, 0);
      std::vector<std::string> segments = c.segments(server.port(), auth);
      for (std::size_t i = 0; i < segments.size(); ++i) {
        if (i > 0) std::this_thread::sleep_for(c.pause);
        (void)raw.Send(segments[i]);
      }
      if (c.shut) raw.ShutdownWrites();
      bool closed = false;
      const std::string got = raw.ReadAll(&closed);
      std::fprintf(dump, "=== [%s] %s\n%s  closed=%d\n", config.name.c_str(), c.name.c_str(),
                   Show(got).c_str(), closed ? 1 : 0);
    }
  }
  if (dump != stdout) std::fclose(dump);
}

// ---- The late-body path (d93891a) and Receive (02263cd) ----

struct Timed {
  std::string answer;
  bool closed = false;
  double seconds = 0;
};

// Headers and `first` body bytes of a plain ingest request declaring `declared`, then nothing.
Timed Stall(int port, std::size_t declared, std::size_t first) {
  Raw raw(port);
  const std::string body = ExperienceJson("stall", 40.0);
  const auto start = Clock::now();
  raw.Send(PostHead(port, kExperiences, declared) + body.substr(0, first));
  Timed t;
  t.answer = raw.ReadAll(&t.closed, Ms(10000), Ms(12000));
  t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return t;
}

// A client that stops mid-body is cut at read_timeout_s (1 s here) with a 400 that closes, on
// both paths; the plain one counts as a plain read.
TEST(Review15LateBody, AStalledBodyIsCutAtTheReadTimeoutOnBothPaths) {
  for (bool plain : {true, false}) {
    HttpOptions http;
    http.read_timeout_s = 1;
    http.read_plain_requests = plain;
    TestServer server(http);
    const long long before = PlainRequestsRead();
    Timed t = Stall(server.port(), 500, 100);
    SCOPED_TRACE(plain ? "plain" : "cpp-httplib");
    EXPECT_EQ(PlainRequestsRead() - before, plain ? 1 : 0);
    EXPECT_EQ(t.answer.rfind("HTTP/1.1 400 Bad Request", 0), 0u) << t.answer;
    EXPECT_NE(t.answer.find("Connection: close\r\n"), std::string::npos);
    EXPECT_TRUE(t.closed);
    EXPECT_GE(t.seconds, 0.95);
    EXPECT_LE(t.seconds, 1.5);
  }
}

// A body dripped a byte every 400 ms (each recv well within the read timeout) is cut by
// ConnectionWatch at request_timeout_s (2 s), without an answer, on both paths.
TEST(Review15LateBody, ADrippedBodyIsCutByTheWatch) {
  for (bool plain : {true, false}) {
    HttpOptions http;
    http.read_timeout_s = 5;
    http.request_timeout_s = 2;
    http.read_plain_requests = plain;
    TestServer server(http);
    Raw raw(server.port());
    const auto start = Clock::now();
    raw.Send(PostHead(server.port(), kExperiences, 400));
    bool cut = false;
    for (int i = 0; i < 20 && !cut; ++i) {
      std::this_thread::sleep_for(Ms(400));
      if (!raw.Send("x")) cut = true;
      pollfd p{raw.fd, POLLIN, 0};
      if (::poll(&p, 1, 0) > 0) cut = true;
    }
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    SCOPED_TRACE(plain ? "plain" : "cpp-httplib");
    EXPECT_TRUE(cut);
    EXPECT_LE(s, 4.0);
    bool closed = false;
    const std::string rest = raw.ReadAll(&closed, Ms(500));
    EXPECT_TRUE(rest.empty() || rest.rfind("HTTP/1.1 400", 0) == 0) << rest;
  }
}

// Stop while plain requests' bodies are stalled: Shutdown ends within 2 s, and the clients get
// a 503 (OnError while stopping) or the end of the stream.
TEST(Review15LateBody, StopDuringStalledPlainBodiesEndsWithinTwoSeconds) {
  auto server = std::make_unique<TestServer>();
  std::vector<std::unique_ptr<Raw>> raws;
  for (int i = 0; i < 4; ++i) {
    raws.push_back(std::make_unique<Raw>(server->port()));
    raws.back()->Send(PostHead(server->port(), kExperiences, 500) + "{\"id\":");
  }
  std::this_thread::sleep_for(Ms(300));
  const auto start = Clock::now();
  server->Shutdown();
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_LT(s, 2.0);
  for (auto& r : raws) {
    bool closed = false;
    const std::string got = r->ReadAll(&closed, Ms(500));
    EXPECT_TRUE(got.empty() || got.rfind("HTTP/1.1 503", 0) == 0) << got;
  }
}

// No busy loop while bodies are stalled: 8 connections stalled for 1.5 s cost well under
// 0.1 s of CPU (the process's, server and client).
TEST(Review15LateBody, StalledBodiesDoNotSpin) {
  TestServer server;
  std::vector<std::unique_ptr<Raw>> raws;
  for (int i = 0; i < 8; ++i) {
    raws.push_back(std::make_unique<Raw>(server.port()));
    raws.back()->Send(PostHead(server.port(), i % 2 ? kQuery : kExperiences, 500) + "{");
  }
  std::this_thread::sleep_for(Ms(200));
  rusage a{}, b{};
  getrusage(RUSAGE_SELF, &a);
  std::this_thread::sleep_for(Ms(1500));
  getrusage(RUSAGE_SELF, &b);
  const double cpu = (b.ru_utime.tv_sec - a.ru_utime.tv_sec) + (b.ru_stime.tv_sec - a.ru_stime.tv_sec) +
                     ((b.ru_utime.tv_usec - a.ru_utime.tv_usec) + (b.ru_stime.tv_usec - a.ru_stime.tv_usec)) / 1e6;
  std::printf("CPU while 8 bodies stall for 1.5 s: %.4f s\n", cpu);
  EXPECT_LT(cpu, 0.1);
}

// A late body followed, in the same segment, by the next request: the body is read by its
// length and the next request is answered, on both paths alike.
TEST(Review15LateBody, ALateBodyWithTheNextRequestBehindIt) {
  std::string got[2];
  int i = 0;
  for (bool plain : {true, false}) {
    HttpOptions http;
    http.read_plain_requests = plain;
    TestServer server(http);
    Seed(server, "");
    Raw raw(server.port());
    const std::string b = ExperienceJson("lb1", 40.0);
    raw.Send(PostHead(server.port(), kExperiences, b.size()));
    std::this_thread::sleep_for(Ms(150));
    raw.Send(b + PostHead(server.port(), kQuery, kQueryBody.size()) + kQueryBody);
    bool closed = false;
    got[i++] = raw.ReadAll(&closed);
    EXPECT_FALSE(closed);
  }
  EXPECT_EQ(got[0], got[1]);
  EXPECT_NE(got[0].find("HTTP/1.1 201"), std::string::npos) << got[0];
  EXPECT_NE(got[0].find("HTTP/1.1 200"), std::string::npos) << got[0];
}

// ---- CheckHeaderBytes (674874e) ----

struct Probe {
  std::string name;
  std::string extra;  // header lines added to a GET /v1/casebases
  bool refused;       // expected: 400 bad_request from the check
};

std::string Exchange(TestServer& server, const std::string& bytes, bool one_byte_segments,
                     bool* closed) {
  Raw raw(server.port());
  if (one_byte_segments) {
    for (char c : bytes) {
      raw.Send(std::string(1, c));
      std::this_thread::sleep_for(Ms(1));
    }
  } else {
    raw.Send(bytes);
  }
  return raw.ReadAll(closed);
}

// Valid requests that must keep their 200 and their connection.
TEST(Review15HeaderCheck, ValidFormsAreNotRefused) {
  TestServer server;
  const std::string line = "GET /v1/casebases HTTP/1.1\r\n" + Host(server.port());
  const std::vector<Probe> probes = {
      {"colons and tabs in a value", "X-A: a:b:\tc\t:d\r\n", false},
      {"tab after the colon", "X-A:\tv\r\n", false},
      {"no space after the colon", "X-A:v\r\n", false},
      {"trailing white space", "X-A: v \t\r\n", false},
      {"bare CR inside a value", "X-A: a\rb\r\n", false},
      {"UTF-8 in a value", "X-A: caf\xc3\xa9\r\n", false},
      {"empty value", "X-A:\r\n", false},
      {"a query with odd bytes", "", false},
  };
  for (const Probe& p : probes) {
    for (bool bytewise : {false, true}) {
      SCOPED_TRACE(p.name + (bytewise ? " (1-byte segments)" : ""));
      const std::string target = p.name == "a query with odd bytes"
                                     ? "GET /v1/casebases?x=a%20b:c&y=%7E~!$'()*,;= HTTP/1.1\r\n" + Host(server.port())
                                     : line;
      bool closed = false;
      const std::string got = Exchange(server, target + p.extra + "\r\n", bytewise, &closed);
      EXPECT_EQ(got.rfind("HTTP/1.1 200", 0), 0u) << got;
      EXPECT_FALSE(closed);
    }
  }
  // Pipelined: three in one segment, then a POST with Expect: 100-continue (cpp-httplib path).
  bool closed = false;
  std::string got = Exchange(server, line + "\r\n" + line + "X-A: 1\r\n\r\n" + line + "\r\n", false, &closed);
  std::size_t count = 0;
  for (std::size_t at = got.find("HTTP/1.1 200"); at != std::string::npos; at = got.find("HTTP/1.1 200", at + 1)) ++count;
  EXPECT_EQ(count, 3u) << got;
  Seed(server, "");
  Raw raw(server.port());
  const std::string b = ExperienceJson("cont1", 40.0);
  raw.Send(PostHead(server.port(), kExperiences, b.size(), "Expect: 100-continue\r\n"));
  std::this_thread::sleep_for(Ms(150));
  raw.Send(b);
  got = raw.ReadAll(&closed);
  EXPECT_EQ(got.rfind("HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 201", 0), 0u) << got;
}

// Malformed lines that the check lets through (false negatives), each reaching cpp-httplib:
// a Content-Length that cpp-httplib percent-decodes, a bare CR that a front end may take as
// a line end, control bytes in a name. Each assertion states what 02263cd does.
TEST(Review15HeaderCheck, MalformedFormsThatAreNotRefused) {
  TestServer server;
  Seed(server, "");
  const std::string line = "GET /v1/casebases HTTP/1.1\r\n" + Host(server.port());
  for (const std::string& extra :
       {std::string("X-A: a\rContent-Length: 5\r\n"), std::string("Content-Length\v: 5\r\n"),
        std::string("Content-Length\x01: 5\r\n"), std::string("Content-Length:\r\n")}) {
    bool closed = false;
    const std::string got = Exchange(server, line + extra + "\r\n", false, &closed);
    EXPECT_EQ(got.rfind("HTTP/1.1 200", 0), 0u) << got;  // kept: 200 with Keep-Alive
    EXPECT_FALSE(closed);
  }
  // "Content-Length: 1%30" on the query route: a front end reading "1" (atoi) forwards one
  // byte; bblib reads ten (the rest of the next request) and answers it as one query.
  const std::string body = "0123456789";
  bool closed = false;
  const std::string got = Exchange(
      server,
      "POST " + kQuery + " HTTP/1.1\r\n" + Host(server.port()) +
          "Content-Type: application/json\r\nContent-Length: 1%30\r\n\r\n" + body,
      false, &closed);
  EXPECT_EQ(got.rfind("HTTP/1.1 400", 0), 0u) << got;  // the 10 bytes parsed as JSON: 400 bad JSON
  EXPECT_NE(got.find("Keep-Alive"), std::string::npos) << got;  // and the connection is kept
}

// ---- RenderDeferred (02263cd) ----

// A cors_origin holding CR LF: set_header drops the header (every answer cpp-httplib's map
// writes), RenderDeferred's 2xx branch writes it as it is (a header injected into the answer).
TEST(Review15Deferred, ACorsOriginWithCrLfIsWrittenOnlyByTheDeferredAnswer) {
  HttpOptions http;
  http.cors_origin = "https://ui.example\r\nX-Injected: 1";
  TestServer server(http);
  Seed(server, "");
  const std::string b = ExperienceJson("inj1", 40.0);
  bool closed = false;
  const std::string deferred = Exchange(server, PostHead(server.port(), kExperiences, b.size()) + b, false, &closed);
  const std::string query = Exchange(server, PostHead(server.port(), kQuery, kQueryBody.size()) + kQueryBody, false, &closed);
  EXPECT_EQ(query.find("X-Injected"), std::string::npos) << query;
  EXPECT_EQ(deferred.find("X-Injected"), std::string::npos) << deferred;
}

// The answers of Stop to stalled bodies (OnError's 400 -> 503), on the plain path and on
// cpp-httplib's (Accept-Encoding: gzip is not taken by the scanner): printed, so that the
// two binaries' outputs can be compared (headers, their order, the security headers).
TEST(Review15Stop, PrintTheAnswersOfStopToStalledBodies) {
  auto server = std::make_unique<TestServer>();
  std::vector<std::unique_ptr<Raw>> raws;
  for (const std::string& extra : {std::string(""), std::string("Accept-Encoding: gzip\r\n")}) {
    raws.push_back(std::make_unique<Raw>(server->port()));
    raws.back()->Send(PostHead(server->port(), kQuery, 500, extra) + "{\"state\":");
  }
  std::this_thread::sleep_for(Ms(300));
  server->Shutdown();
  for (auto& r : raws) {
    bool closed = false;
    const std::string got = r->ReadAll(&closed, Ms(500));
    std::printf("--- answer of Stop:\n%s  closed=%d\n", Show(got).c_str(), closed ? 1 : 0);
    EXPECT_EQ(got.rfind("HTTP/1.1 503", 0), 0u) << got;
  }
}

// Plain refusals before the body (401 without a token, 403 for a foreign Host, 413, 415) whose
// "body" is a whole authorized request, sent with the headers or 150 ms later: one answer, the
// connection ends, nothing stored; on both paths alike. A refusal of a request that declares
// "Content-Length: 0" keeps its connection, and the next request is answered.
TEST(Review15LateBody, PlainRefusalsNeverRunTheBody) {
  HttpOptions http;
  http.token = "tok";
  std::string got[2][2];
  int i = 0;
  for (bool plain : {true, false}) {
    http.read_plain_requests = plain;
    TestServer server(http);
    Seed(server, "tok");
    const int port = server.port();
    const std::string b = ExperienceJson("smug1", 40.0);
    const std::string inner = PostHead(port, kExperiences, b.size(), "Authorization: Bearer tok\r\n") + b;
    const std::vector<std::string> heads = {
        PostHead(port, kExperiences, inner.size()),  // no token: 401
        "POST " + kQuery + " HTTP/1.1\r\nHost: evil.example\r\nAuthorization: Bearer tok\r\n"
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(inner.size()) + "\r\n\r\n",
        "POST " + kQuery + " HTTP/1.1\r\n" + Host(port) + "Authorization: Bearer tok\r\n"
        "Content-Type: text/plain\r\nContent-Length: " + std::to_string(inner.size()) + "\r\n\r\n",
    };
    for (int late = 0; late < 2; ++late) {
      for (const std::string& head : heads) {
        Raw raw(port);
        if (late) {
          raw.Send(head);
          std::this_thread::sleep_for(Ms(150));
          (void)raw.Send(inner);
        } else {
          raw.Send(head + inner);
        }
        bool closed = false;
        const std::string answer = raw.ReadAll(&closed);
        got[i][late] += answer;
        EXPECT_TRUE(closed) << answer;
        EXPECT_EQ(answer.find("HTTP/1.1 201"), std::string::npos) << answer;
        EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
      }
    }
    Raw raw(port);
    raw.Send(PostHead(port, kExperiences, 0) + PostHead(port, kQuery, kQueryBody.size(),
             "Authorization: Bearer tok\r\n") + kQueryBody);
    bool closed = false;
    const std::string two = raw.ReadAll(&closed);
    EXPECT_EQ(two.rfind("HTTP/1.1 401", 0), 0u) << two;
    EXPECT_NE(two.find("HTTP/1.1 200 OK"), std::string::npos) << two;
    EXPECT_FALSE(closed);
    ++i;
  }
  EXPECT_EQ(got[0][0], got[1][0]);
  EXPECT_EQ(got[0][1], got[1][1]);
}

}  // namespace
}  // namespace bblib
