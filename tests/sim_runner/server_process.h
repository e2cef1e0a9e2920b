// `bblib serve` of this build (BBLIB_BIN_DIR) as a child process on 127.0.0.1, for the sim
// runner's tests against a real server: a library file in a temporary directory, an OS-chosen
// port on the first start, the same port and file on a restart. Stopped with SIGTERM when
// destroyed, or killed with SIGKILL by Kill() (a crash). Not thread-safe.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "clients/cpp/client.h"

extern char** environ;

namespace bblib::sim::test_server {

inline std::string BinaryPath(const std::string& name) {
  return std::string(BBLIB_BIN_DIR) + "/" + name;
}

// The hexapod case base's experience count on the server at `url` (-1 if it cannot be read).
inline std::int64_t ServerExperiences(const std::string& url) {
  client::ClientOptions options;
  options.url = url;
  auto c = client::Client::Create(options);
  if (!c.ok()) return -1;
  auto infos = (*c)->ListCaseBases();
  if (!infos.ok()) return -1;
  for (const auto& info : *infos)
    if (info.name == "hexapod") return info.counts.experiences;
  return -1;
}

inline bool ServerBuilt() { return std::filesystem::exists(BinaryPath("bblib")); }

class ServerProcess {
 public:
  // Starts the server on `db`; port 0 lets the OS choose.
  explicit ServerProcess(std::string db, int port = 0) : db_(std::move(db)) { Start(port); }
  ~ServerProcess() { Stop(SIGTERM); }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  bool running() const { return pid_ > 0; }

  // SIGKILL, as a crash: nothing is flushed or checkpointed.
  void Kill() { Stop(SIGKILL); }
  // Starts again on the same port and library file; false when it does not come up in 10 s.
  bool Restart() {
    Stop(SIGTERM);
    const int port = port_;
    for (int attempt = 0; attempt < 20; ++attempt) {  // the port may be held for a moment
      if (Start(port)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    return false;
  }

 private:
  bool Start(int port) {
    const std::string binary = BinaryPath("bblib");
    const std::string port_file = db_ + ".port";
    std::filesystem::remove(port_file);
    std::vector<std::string> args = {binary,        "serve",   "--db",
                                     db_,           "--port",  std::to_string(port),
                                     "--port-file", port_file, "--no-log"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    port_ = 0;
    if (posix_spawn(&pid_, binary.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
      return false;
    }
    for (int i = 0; i < 200 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {  // it exited (port taken, bad db)
        pid_ = -1;
        return false;
      }
      std::ifstream in(port_file);
      in >> port_;
    }
    return port_ > 0;
  }
  void Stop(int signal) {
    if (pid_ <= 0) return;
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  std::string db_;
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace bblib::sim::test_server
