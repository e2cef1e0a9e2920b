// Debian's chromium driven from tests: found on PATH, run headless as a one-shot command
// (--dump-dom, --screenshot) or kept running with --remote-debugging-pipe and spoken to over the
// DevTools protocol (NUL-separated JSON on fds 3 and 4). Test helper; one thread at a time.
#pragma once

#include <sys/types.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace bblib::testing {

// The chromium binary on PATH ("chromium", then "chromium-browser"), or empty.
std::string FindChromium();

// Runs `chromium --headless --disable-gpu --no-sandbox <args>` with stdout to `out_file` (stderr
// discarded) and a 90 s limit; returns the exit status.
int RunChromium(const std::string& binary, const std::string& profile_dir, const std::string& args,
                const std::string& out_file);

class ChromiumSession {
 public:
  // Starts headless chromium with the pipe and attaches to a new blank page; null on failure.
  static std::unique_ptr<ChromiumSession> Start(const std::string& binary,
                                                const std::string& profile_dir);
  ~ChromiumSession();  // closes the browser (killed when it does not exit within 5 s)

  // Sends a command (to the page when `page` is true) and returns its "result"; a protocol
  // error or a 30 s silence is a test failure and returns null.
  nlohmann::json Call(const std::string& method, const nlohmann::json& params, bool page = true);
  // Evaluates an expression in the page and returns its value (by value; promises awaited).
  nlohmann::json Evaluate(const std::string& expression);
  // Polls `expression` every 100 ms until it is true; false after `seconds`.
  bool WaitFor(const std::string& expression, double seconds);

 private:
  ChromiumSession() = default;
  pid_t pid_ = -1;
  int to_browser_ = -1;
  int from_browser_ = -1;
  int next_id_ = 1;
  std::string session_;
  std::string buffer_;
};

}  // namespace bblib::testing
