#include "tests/storage/pg_serve_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

extern char** environ;

namespace bblib::testing {

std::string WithUrlParameter(const std::string& url, const std::string& key,
                             const std::string& value) {
  return url + (url.find('?') == std::string::npos ? "?" : "&") + key + "=" + value;
}

namespace {

// Spawns `args` with stdout and stderr sent to `out_file`; returns the pid or -1.
pid_t Spawn(const std::vector<std::string>& args, const std::string& out_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  int failed = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return failed == 0 ? pid : -1;
}

int ExitStatus(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1; }

}  // namespace

ServeProcess::ServeProcess(const std::string& db, const std::string& log_file,
                           const std::vector<std::string>& extra, double wait_s) {
  std::string port_file = log_file + ".port";
  std::filesystem::remove(port_file);
  std::vector<std::string> args = {std::string(BBLIB_BIN_DIR) + "/bblib",
                                   "serve",
                                   "--db",
                                   db,
                                   "--port",
                                   "0",
                                   "--port-file",
                                   port_file,
                                   "--no-log"};
  args.insert(args.end(), extra.begin(), extra.end());
  pid_ = Spawn(args, log_file);
  auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(wait_s * 1000));
  while (pid_ > 0 && port_ == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    int raw = 0;
    if (waitpid(pid_, &raw, WNOHANG) == pid_) {  // it exited (bad library, database down)
      pid_ = -1;
      exit_code_ = ExitStatus(raw);
      return;
    }
    std::ifstream in(port_file);
    in >> port_;
  }
}

ServeProcess::~ServeProcess() {
  if (pid_ > 0) Stop();
}

int ServeProcess::Stop() {
  if (pid_ <= 0) return exit_code_;
  kill(pid_, SIGTERM);
  int raw = 0;
  waitpid(pid_, &raw, 0);
  pid_ = -1;
  exit_code_ = ExitStatus(raw);
  return exit_code_;
}

std::pair<int, std::string> RunBblib(const std::vector<std::string>& args, double limit_s) {
  std::string out_file =
      std::filesystem::temp_directory_path() / ("bblib_run_" + std::to_string(::getpid()) + ".txt");
  std::vector<std::string> full = {std::string(BBLIB_BIN_DIR) + "/bblib"};
  full.insert(full.end(), args.begin(), args.end());
  pid_t pid = Spawn(full, out_file);
  if (pid <= 0) return {-1, "cannot start bblib"};
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int>(limit_s * 1000));
  int raw = 0;
  int code = -1;
  while (true) {
    if (waitpid(pid, &raw, WNOHANG) == pid) {
      code = ExitStatus(raw);
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &raw, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::ifstream in(out_file);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(out_file);
  return {code, text.str()};
}

std::string UncleanUnavailable(int status, const std::string& retry_after,
                               const std::string& body) {
  if (status != 503) return "status " + std::to_string(status) + ": " + body;
  int seconds = std::atoi(retry_after.c_str());
  if (retry_after.empty() || seconds < 1 || std::to_string(seconds) != retry_after) {
    return "Retry-After is '" + retry_after + "'";
  }
  nlohmann::json json = nlohmann::json::parse(body, nullptr, false);
  if (json.is_discarded() || !json.is_object() || json.size() != 1 || !json.contains("error")) {
    return "not the error body: " + body;
  }
  const auto& error = json["error"];
  if (!error.is_object() || error.value("code", "") != "unavailable" ||
      !error.contains("message") || !error["message"].is_string() || !error.contains("details") ||
      !error["details"].is_object()) {
    return "not the error body: " + body;
  }
  std::string message = error["message"];
  if (message.empty() || message.find('\n') != std::string::npos) {
    return "the message is empty or several lines: " + body;
  }
  const char* password = std::getenv("PGPASSWORD");
  std::vector<std::string> internal = {"pqxx",     "std::",   "exception", "terminate called",
                                       "what()",   "SELECT ", "UPDATE ",   "INSERT ",
                                       "SAVEPOINT"};
  if (password != nullptr && *password != '\0') internal.push_back(password);
  for (const auto& word : internal) {
    if (message.find(word) != std::string::npos) return "internal text '" + word + "': " + body;
  }
  return "";
}

}  // namespace bblib::testing
