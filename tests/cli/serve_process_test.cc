// End-to-end tests of `bblib serve` as a process of its own on an OS-chosen port: its flags
// (--max-body, --sync, --no-log), its stop on SIGTERM, its request log and /metrics, over raw
// HTTP/1.1 on 127.0.0.1.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/cli/cli_fixture.h"
#include "tests/testing/serve_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::Bblib;
using testing::CliRun;
using testing::ReadFile;
using testing::TempDir;

// `bblib serve --db served.db` with `flags` on an OS-chosen port, its stderr (the request log
// unless `flags` say --no-log) in serve_stderr.txt; waits (bounded: 30 s) for its port file.
testing::ServeProcess StartServe(const TempDir& dir, const std::vector<std::string>& flags) {
  testing::ServeOptions options;
  options.db = dir.File("served.db");
  options.flags = flags;
  options.port_file = dir.File("port");
  options.stderr_file = dir.File("serve_stderr.txt");
  return testing::ServeProcess(options);
}

// One request on a new connection (it says "Connection: close"); the answer as sent, read until
// the server closes the connection (10 s at most).
std::string Http(int port, const std::string& request_line, const std::string& headers = "",
                 const std::string& body = "") {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    const std::string request = request_line + " HTTP/1.1\r\nHost: 127.0.0.1:" +
                                std::to_string(port) + "\r\nConnection: close\r\n" + headers +
                                "\r\n" + body;
    (void)::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    timeval timeout{10, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    char buffer[4096];
    for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) {
      answer.append(buffer, static_cast<std::size_t>(n));
    }
  }
  if (fd >= 0) ::close(fd);
  return answer;
}

std::string JsonHeaders(std::size_t length) {
  return "Content-Type: application/json\r\nContent-Length: " + std::to_string(length) + "\r\n";
}

// A SIGTERM that comes right after the port is bound (before the server listens) stops it as
// one that comes later does: exit 0 within 2 s. Before session 11 such a signal was lost
// (cpp-httplib's stop() does nothing until listening has begun) and the server ran on.
TEST(CliTest, ServeStopsOnASigtermRightAfterItBinds) {
  TempDir dir;
  const std::string port_file = dir.File("port"), err_file = dir.File("serve_stderr.txt");
  for (int round = 0; round < 20; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::filesystem::remove(port_file);
    std::vector<std::string> args = {std::string(BBLIB_BIN_DIR) + "/bblib", "serve", "--db",
                                      dir.File("served.db"), "--port", "0", "--port-file",
                                      port_file, "--no-log"};
    const pid_t pid = fork();
    if (pid == 0) {
      std::vector<char*> argv;
      for (auto& arg : args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      if (!freopen("/dev/null", "w", stdout) || !freopen(err_file.c_str(), "w", stderr)) _exit(126);
      execv(argv[0], argv.data());
      _exit(127);
    }
    // The port file is written just before the server listens: the signal is sent the moment
    // it appears (a tight, bounded poll), so some rounds catch the server before it listens.
    for (int i = 0; i < 3'000'000 && !std::filesystem::exists(port_file); ++i) {
      std::this_thread::sleep_for(std::chrono::microseconds(10));
    }
    ASSERT_TRUE(std::filesystem::exists(port_file)) << ReadFile(err_file);
    kill(pid, SIGTERM);
    int status = 0;
    pid_t done = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while ((done = waitpid(pid, &status, WNOHANG)) == 0 &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (done == 0) {  // still running: fail, and do not leave it behind
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "the server did not stop within 2 s of SIGTERM";
    }
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(err_file);
  }
}

// --max-body takes whole byte counts from 1 to 1 GiB; anything else is refused by name before
// the library is opened.
TEST(CliTest, ServeRefusesABadMaxBody) {
  TempDir dir;
  for (const std::string value :
       {"0", "-1", "abc", "12abc", "1073741825", "99999999999999999999"}) {
    SCOPED_TRACE(value);
    CliRun run = Bblib(dir, "serve --db " + dir.File("lib.db") + " --port 0 --max-body " + value);
    EXPECT_NE(run.code, 0);
    EXPECT_NE(run.err.find("--max-body: the largest body is a whole number of bytes from 1 to "
                           "1073741824 (1 GiB)"),
              std::string::npos)
        << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir.File("lib.db")));
  }
  // The bounds themselves are taken: the server starts with either.
  for (const std::string value : {"1", "1073741824"}) {
    SCOPED_TRACE(value);
    testing::ServeProcess server = StartServe(dir, {"--max-body", value, "--no-log"});
    EXPECT_GT(server.port(), 0) << ReadFile(server.options().stderr_file);
    if (server.pid() > 0) {
      EXPECT_EQ(server.Stop(), 0);
    }
  }
}

// --max-body 1000: a body declared over 1000 bytes is a 413 from its headers (the body is never
// sent here: the answer comes without it), one of 1000 bytes is read (and judged: 400); import
// keeps its own larger cap.
TEST(CliTest, ServeCapsBodiesAtMaxBodyBeforeTheyAreRead) {
  TempDir dir;
  testing::ServeProcess server = StartServe(dir, {"--max-body", "1000", "--no-log"});
  ASSERT_GT(server.port(), 0) << ReadFile(server.options().stderr_file);
  std::string over = Http(server.port(), "POST /v1/casebases/hexapod/behaviors", JsonHeaders(1001));
  EXPECT_EQ(over.rfind("HTTP/1.1 413", 0), 0u) << over;
  EXPECT_NE(over.find("too_large"), std::string::npos) << over;
  EXPECT_NE(over.find("1000"), std::string::npos) << over;  // the message names the cap
  const std::string at_cap = "{\"name\": 5}" + std::string(1000 - 11, ' ');
  std::string read = Http(server.port(), "POST /v1/casebases/hexapod/behaviors",
                          JsonHeaders(at_cap.size()), at_cap);
  EXPECT_EQ(read.rfind("HTTP/1.1 400", 0), 0u) << read;
  const std::string document = "{" + std::string(1500, ' ') + "}";
  std::string import = Http(server.port(), "POST /v1/casebases/hexapod/import",
                            JsonHeaders(document.size()), document);
  EXPECT_EQ(import.find("HTTP/1.1 413"), std::string::npos) << import;
  EXPECT_EQ(server.Stop(), 0);
}

// --sync reaches the library: /metrics reports the synchronous mode the write connection was
// opened with (FULL by default).
TEST(CliTest, ServeReportsItsSyncModeInMetrics) {
  for (const auto& [flags, mode] :
       std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--no-log"}, "full"},
           {{"--no-log", "--sync", "normal"}, "normal"},
           {{"--no-log", "--sync", "full"}, "full"}}) {
    SCOPED_TRACE(mode);
    TempDir dir;
    testing::ServeProcess server = StartServe(dir, flags);
    ASSERT_GT(server.port(), 0) << ReadFile(server.options().stderr_file);
    std::string metrics = Http(server.port(), "GET /metrics");
    EXPECT_NE(metrics.find("\nbblib_library_synchronous{mode=\"" + mode + "\"} 1\n"),
              std::string::npos)
        << metrics;
    EXPECT_EQ(server.Stop(), 0);
    EXPECT_EQ(ReadFile(server.options().stderr_file).find("ts="), std::string::npos);  // --no-log
  }
  TempDir dir;
  CliRun bad = Bblib(dir, "serve --db " + dir.File("lib.db") + " --port 0 --sync off");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--sync"), std::string::npos) << bad.err;
}

// One line per request on stderr: ts (UTC, seconds), method, route (the pattern, quoted;
// "unmatched" for an unknown path), status, bytes_in (the body read), bytes_out (the answer's
// body), ms (from the headers to the log).
TEST(CliTest, ServeLogsOneLinePerRequest) {
  TempDir dir;
  const std::time_t begin = std::time(nullptr);
  testing::ServeProcess server = StartServe(dir, {});
  ASSERT_GT(server.port(), 0) << ReadFile(server.options().stderr_file);
  const std::string behavior =
      R"({"name": "pattern", "type": "parameter", "parameters": {"walking_speed": )"
      R"({"SpeedX": 50, "LengthFactor": 0.5}, "posture": {"BodyHeight": 0.25}}})";
  struct Sent {
    std::string method, route;
    int status;
    std::size_t bytes_in;
    std::string answer;
  };
  std::vector<Sent> sent = {
      {"GET", "/v1/health", 200, 0, Http(server.port(), "GET /v1/health")},
      {"POST", "/v1/casebases/{cb}/behaviors", 201, behavior.size(),
       Http(server.port(), "POST /v1/casebases/hexapod/behaviors", JsonHeaders(behavior.size()),
            behavior)},
      {"GET", "/v1/casebases/{cb}/behaviors/{name}", 200, 0,
       Http(server.port(), "GET /v1/casebases/hexapod/behaviors/pattern")},
      {"GET", "unmatched", 404, 0, Http(server.port(), "GET /v1/nowhere")},
      // Refused before its body is read (bytes_in 0); the answer is sent by a content provider.
      {"POST", "unmatched", 404, 0, Http(server.port(), "POST /v1/nowhere", JsonHeaders(2), "{}")},
      {"DELETE", "/v1/casebases/{cb}/experiences", 400, 0,
       Http(server.port(), "DELETE /v1/casebases/hexapod/experiences")},
  };
  EXPECT_EQ(server.Stop(), 0);
  const std::time_t end = std::time(nullptr);
  std::vector<std::string> lines;
  std::istringstream err(ReadFile(server.options().stderr_file));
  for (std::string line; std::getline(err, line);) {
    if (line.rfind("ts=", 0) == 0) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), sent.size()) << ReadFile(server.options().stderr_file);
  const std::regex format(
      R"re(ts=(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ) method=(\S+) route="([^"]*)" status=(\d+) )re"
      R"re(bytes_in=(\d+) bytes_out=(\d+) ms=(\d+\.\d{3}))re");
  for (std::size_t i = 0; i < sent.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    std::smatch field;
    ASSERT_TRUE(std::regex_match(lines[i], field, format));
    std::tm utc{};
    ASSERT_NE(strptime(field[1].str().c_str(), "%Y-%m-%dT%H:%M:%SZ", &utc), nullptr);
    const std::time_t when = timegm(&utc);
    EXPECT_GE(when, begin);
    EXPECT_LE(when, end);
    EXPECT_EQ(field[2], sent[i].method);
    EXPECT_EQ(field[3], sent[i].route);
    EXPECT_EQ(std::stoi(field[4]), sent[i].status);
    EXPECT_EQ(sent[i].answer.rfind("HTTP/1.1 " + std::to_string(sent[i].status), 0), 0u)
        << sent[i].answer;
    EXPECT_EQ(std::stoul(field[5]), sent[i].bytes_in);
    const std::size_t body = sent[i].answer.size() - (sent[i].answer.find("\r\n\r\n") + 4);
    EXPECT_EQ(std::stoul(field[6]), body);
    EXPECT_GE(std::stod(field[7]), 0.0);
    EXPECT_LT(std::stod(field[7]), 60000.0);
  }
}

}  // namespace
}  // namespace bblib
