#include "tests/testing/serve_process.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>

extern char** environ;

namespace bblib::testing {

pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& stdout_file,
                   const std::string& stderr_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  constexpr int kFlags = O_WRONLY | O_CREAT | O_TRUNC;
  if (!stderr_file.empty()) {
    posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(), kFlags, 0644);
  }
  if (!stdout_file.empty() && stdout_file == stderr_file) {
    posix_spawn_file_actions_adddup2(&actions, 2, 1);
  } else if (!stdout_file.empty()) {
    posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), kFlags, 0644);
  }
  std::vector<std::string> copy = argv;
  std::vector<char*> pointers;
  for (auto& a : copy) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  pid_t pid = -1;
  const int failed = posix_spawn(&pid, pointers[0], &actions, nullptr, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return failed == 0 ? pid : -1;
}

int ExitCodeOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return -WTERMSIG(wait_status);
  return ServeProcess::kNoExit;
}

ServeProcess::ServeProcess(ServeOptions options) : options_(std::move(options)) {
  if (options_.port_file.empty()) options_.port_file = options_.db + ".port";
  Start(options_.port);
}

ServeProcess::ServeProcess(const std::string& db, const std::string& log_file,
                           const std::vector<std::string>& extra, double wait_s)
    : ServeProcess(ServeOptions{.db = db,
                                .flags = extra,
                                .no_log = true,
                                .port = 0,
                                .port_file = log_file + ".port",
                                .stderr_file = log_file,
                                .stdout_file = log_file,
                                .wait_s = wait_s}) {}

ServeProcess::~ServeProcess() { Stop(); }

bool ServeProcess::Start(int port) {
  std::filesystem::remove(options_.port_file);
  std::vector<std::string> args = {std::string(BBLIB_BIN_DIR) + "/bblib",
                                   "serve",
                                   "--db",
                                   options_.db,
                                   "--port",
                                   std::to_string(port),
                                   "--port-file",
                                   options_.port_file};
  if (options_.no_log) args.push_back("--no-log");
  args.insert(args.end(), options_.flags.begin(), options_.flags.end());
  port_ = 0;
  exit_code_ = kNoExit;
  pid_ = SpawnProcess(args, options_.stdout_file, options_.stderr_file);
  running_ = pid_ > 0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(options_.wait_s * 1000));
  while (running_) {
    int raw = 0;
    if (waitpid(pid_, &raw, WNOHANG) == pid_) {  // it exited (port taken, bad library, ...)
      running_ = false;
      exit_code_ = ExitCodeOf(raw);
      return false;
    }
    // The server writes the file whole (a rename), so a port read from it is complete.
    std::ifstream in(options_.port_file);
    if (int read = 0; in >> read && read > 0) {
      port_ = read;
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

int ServeProcess::Signal(int signal) {
  if (!running_) return exit_code_;
  kill(pid_, signal);
  int raw = 0;
  while (waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
  }
  running_ = false;
  exit_code_ = ExitCodeOf(raw);
  return exit_code_;
}

int ServeProcess::Stop() { return Signal(SIGTERM); }

int ServeProcess::Kill() { return Signal(SIGKILL); }

bool ServeProcess::Restart() {
  Stop();
  const int port = port_ > 0 ? port_ : options_.port;
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (Start(port)) return true;
    Stop();  // a start that timed out may still run
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  return false;
}

}  // namespace bblib::testing
