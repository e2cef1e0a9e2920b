#include "tests/storage/pg_serve_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

namespace bblib::testing {

std::string WithUrlParameter(const std::string& url, const std::string& key,
                             const std::string& value) {
  return url + (url.find('?') == std::string::npos ? "?" : "&") + key + "=" + value;
}

std::pair<int, std::string> RunBblib(const std::vector<std::string>& args, double limit_s) {
  std::string out_file =
      std::filesystem::temp_directory_path() / ("bblib_run_" + std::to_string(::getpid()) + ".txt");
  std::vector<std::string> full = {std::string(BBLIB_BIN_DIR) + "/bblib"};
  full.insert(full.end(), args.begin(), args.end());
  pid_t pid = SpawnProcess(full, out_file, out_file);
  if (pid <= 0) return {-1, "cannot start bblib"};
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int>(limit_s * 1000));
  int raw = 0;
  int code = -1;
  while (true) {
    if (waitpid(pid, &raw, WNOHANG) == pid) {
      code = ExitCodeOf(raw);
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
