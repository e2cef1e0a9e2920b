// Test helpers for `bblib serve` on a PostgreSQL library: the server of this build
// (BBLIB_BIN_DIR) as a child process on 127.0.0.1 with an OS-chosen port, its stderr in a file;
// a few HTTP checks shared by the fault tests (the cluster's stop and start commands are
// PgRestartCommands() in store_fixtures.h). Not thread-safe (one owner per ServeProcess); the checks are pure.
#pragma once

#include <sys/types.h>

#include <string>
#include <utility>
#include <vector>

namespace bblib::testing {

// `url` (postgresql://...) with one more query parameter `key=value` (already encoded).
std::string WithUrlParameter(const std::string& url, const std::string& key,
                             const std::string& value);

class ServeProcess {
 public:
  // Starts `bblib serve --db db --port 0 --port-file ... --no-log` plus `extra` arguments,
  // stderr to `log_file`; waits up to `wait_s` for the port file. port() is 0 when the server
  // did not come up (exit_code() then tells how it ended, -1 when it still runs).
  ServeProcess(const std::string& db, const std::string& log_file,
               const std::vector<std::string>& extra = {}, double wait_s = 30);
  ~ServeProcess();
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  int port() const { return port_; }
  // SIGTERM and wait; returns the exit status (0: stopped cleanly), or -1 after a signal.
  int Stop();
  int exit_code() const { return exit_code_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int exit_code_ = -1;
};

// Runs `bblib ARGS...` to completion with stdout and stderr captured (together) and a time
// limit; returns the exit status (-1 when killed) and the output.
std::pair<int, std::string> RunBblib(const std::vector<std::string>& args, double limit_s);

// Why an HTTP answer is not a clean "database unavailable" failure: status 503, a Retry-After
// header of whole seconds >= 1, the standard error body ({"error": {"code": "unavailable",
// "message", "details"}}) with no internal text. Empty when it is one.
std::string UncleanUnavailable(int status, const std::string& retry_after, const std::string& body);

}  // namespace bblib::testing
