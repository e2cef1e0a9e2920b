// `bblib serve --db postgresql://...` when the database cannot be reached at start: one line on
// stderr naming the host and the cause, exit status 1, within the connect timeout (twice: the
// store tries a second connection). Needs no PostgreSQL server: a closed port refuses, and a
// socket that accepts but never answers stands for a host that does not respond.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>

#include "tests/storage/pg_serve_process.h"

namespace bblib::testing {
namespace {

using Clock = std::chrono::steady_clock;

// A TCP socket on 127.0.0.1 with an OS-chosen port: listening (connections complete, nothing
// answers) or closed again (connections are refused).
class LocalPort {
 public:
  explicit LocalPort(bool listening) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    socklen_t size = sizeof(address);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &size);
    port_ = ntohs(address.sin_port);
    if (listening) {
      ::listen(fd_, 16);
    } else {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~LocalPort() {
    if (fd_ >= 0) ::close(fd_);
  }
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

struct ServeRun {
  int code;
  std::string output;
  double seconds;
};

ServeRun Serve(const std::string& url) {
  auto begin = Clock::now();
  auto [code, output] = RunBblib({"serve", "--db", url, "--port", "0", "--no-log"}, 30);
  return {code, output, std::chrono::duration<double>(Clock::now() - begin).count()};
}

int Lines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines + (!text.empty() && text.back() != '\n');
}

TEST(PgUnreachableTest, ARefusedConnectionIsOneLineNamingTheHostAndExitsOne) {
  LocalPort closed(false);
  std::string url = "postgresql://bblib:secret@127.0.0.1:" + std::to_string(closed.port()) + "/lab";
  ServeRun run = Serve(url);
  EXPECT_EQ(run.code, 1) << run.output;
  EXPECT_EQ(Lines(run.output), 1) << run.output;
  EXPECT_NE(run.output.find("127.0.0.1"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(std::to_string(closed.port())), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("refused"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("unreachable"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("secret"), std::string::npos) << run.output;
  EXPECT_LT(run.seconds, 5) << run.output;
  std::printf("refused: exit %d after %.2f s: %s", run.code, run.seconds, run.output.c_str());
}

TEST(PgUnreachableTest, AHostThatDoesNotAnswerTimesOutAfterTheConnectTimeout) {
  LocalPort silent(true);
  std::string url =
      "postgresql://bblib@127.0.0.1:" + std::to_string(silent.port()) + "/lab?connect_timeout=2";
  ServeRun run = Serve(url);
  EXPECT_EQ(run.code, 1) << run.output;
  EXPECT_EQ(Lines(run.output), 1) << run.output;
  EXPECT_NE(run.output.find("127.0.0.1"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("timeout"), std::string::npos) << run.output;
  // Two attempts of connect_timeout each (libpq's timer has whole-second resolution).
  EXPECT_GE(run.seconds, 2) << run.output;
  EXPECT_LT(run.seconds, 8) << run.output;
  std::printf("silent: exit %d after %.2f s: %s", run.code, run.seconds, run.output.c_str());
}

}  // namespace
}  // namespace bblib::testing
