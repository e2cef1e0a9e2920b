#include "tests/server/chromium.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

namespace bblib::testing {

std::string FindChromium() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  for (const char* name : {"chromium", "chromium-browser"}) {
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      std::string candidate = dir + "/" + name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  return "";
}

int RunChromium(const std::string& binary, const std::string& profile_dir, const std::string& args,
                const std::string& out_file) {
  std::string command = "timeout 90 " + binary +
                        " --headless --disable-gpu --no-sandbox --no-first-run "
                        "--disable-dev-shm-usage --user-data-dir=" +
                        profile_dir + " " + args + " >" + out_file + " 2>/dev/null";
  int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::unique_ptr<ChromiumSession> ChromiumSession::Start(const std::string& binary,
                                                        const std::string& profile_dir) {
  int to[2], from[2];
  if (::pipe(to) != 0) return nullptr;
  if (::pipe(from) != 0) {
    ::close(to[0]);
    ::close(to[1]);
    return nullptr;
  }
  pid_t pid = ::fork();
  if (pid < 0) return nullptr;
  if (pid == 0) {
    // Child: the protocol's fds are 3 (commands in) and 4 (replies out).
    int in = ::fcntl(to[0], F_DUPFD, 10), out = ::fcntl(from[1], F_DUPFD, 10);
    ::dup2(in, 3);
    ::dup2(out, 4);
    for (int fd = 5; fd < 1024; ++fd) ::close(fd);
    int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::string profile = "--user-data-dir=" + profile_dir;
    ::execl(binary.c_str(), binary.c_str(), "--headless", "--disable-gpu", "--no-sandbox",
            "--no-first-run", "--disable-dev-shm-usage", "--remote-debugging-pipe",
            "--window-size=1400,1000", profile.c_str(), "about:blank", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(to[0]);
  ::close(from[1]);
  std::unique_ptr<ChromiumSession> s(new ChromiumSession());
  s->pid_ = pid;
  s->to_browser_ = to[1];
  s->from_browser_ = from[0];
  nlohmann::json target = s->Call("Target.createTarget", {{"url", "about:blank"}}, false);
  if (!target.contains("targetId")) return nullptr;
  nlohmann::json attached = s->Call("Target.attachToTarget",
                                    {{"targetId", target["targetId"]}, {"flatten", true}}, false);
  if (!attached.contains("sessionId")) return nullptr;
  s->session_ = attached["sessionId"].get<std::string>();
  return s;
}

ChromiumSession::~ChromiumSession() {
  if (pid_ > 0) {
    std::string close = nlohmann::json{{"id", next_id_++}, {"method", "Browser.close"}}.dump();
    close.push_back('\0');
    (void)!::write(to_browser_, close.data(), close.size());
    ::close(to_browser_);
    int status = 0;
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::close(from_browser_);
  }
}

nlohmann::json ChromiumSession::Call(const std::string& method, const nlohmann::json& params,
                                     bool page) {
  int id = next_id_++;
  nlohmann::json message = {{"id", id}, {"method", method}, {"params", params}};
  if (page) message["sessionId"] = session_;
  std::string text = message.dump();
  text.push_back('\0');
  std::size_t sent = 0;
  while (sent < text.size()) {
    ssize_t n = ::write(to_browser_, text.data() + sent, text.size() - sent);
    if (n <= 0) {
      ADD_FAILURE() << "cannot write to chromium";
      return nullptr;
    }
    sent += static_cast<std::size_t>(n);
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (true) {
    // Every complete message in the buffer: events are skipped, our reply returned.
    for (std::size_t end; (end = buffer_.find('\0')) != std::string::npos;) {
      nlohmann::json reply = nlohmann::json::parse(buffer_.substr(0, end), nullptr, false);
      buffer_.erase(0, end + 1);
      if (!reply.is_object() || !reply.contains("id") || reply["id"] != id) continue;
      if (reply.contains("error")) {
        ADD_FAILURE() << method << ": " << reply["error"].dump();
        return nullptr;
      }
      return reply["result"];
    }
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd fd{from_browser_, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&fd, 1, static_cast<int>(left.count())) <= 0) {
      ADD_FAILURE() << method << ": no reply from chromium within 30 s";
      return nullptr;
    }
    char chunk[65536];
    ssize_t n = ::read(from_browser_, chunk, sizeof(chunk));
    if (n <= 0) {
      ADD_FAILURE() << method << ": chromium closed the pipe";
      return nullptr;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

nlohmann::json ChromiumSession::Evaluate(const std::string& expression) {
  nlohmann::json result =
      Call("Runtime.evaluate",
           {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
  if (!result.is_object() || !result.contains("result")) return nullptr;
  return result["result"].value("value", nlohmann::json());
}

bool ChromiumSession::WaitFor(const std::string& expression, double seconds) {
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<long>(seconds * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    if (Evaluate("Boolean(" + expression + ")") == true) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace bblib::testing
