// `bblib serve` of this build (BBLIB_BIN_DIR) as a child process on 127.0.0.1, for the tests
// that run the real server: the CLI's process tests, the crash test, the sim runner against a
// server, the PostgreSQL fault, pool and multi-server tests.
#pragma once

#include <sys/types.h>

#include <limits>
#include <string>
#include <vector>

namespace bblib::testing {

// How a ServeProcess starts the server. The command is
//   bblib serve --db DB --port PORT --port-file PORT_FILE [--no-log] FLAGS...
struct ServeOptions {
  std::string db;                  // a library file or a postgresql:// URL
  std::vector<std::string> flags;  // more arguments, after the ones above
  bool no_log = false;             // --no-log (no request log on stderr); off unless asked for
  int port = 0;                    // 0: the OS chooses (Restart() keeps the chosen one)
  std::string port_file;           // where the server writes its port; "": db + ".port"
  // Where the server's stderr and stdout go: a file (created or truncated), "/dev/null", or ""
  // for this process's own. The same file for both: one file, stdout and stderr in order.
  std::string stderr_file;
  std::string stdout_file = "/dev/null";
  double wait_s = 30;  // how long one start may take to write the port file
};

// One `bblib serve` child process: started by the constructor, which waits (at most
// options.wait_s, polling every 5 ms) until the port file holds a port or the child exits;
// port() is 0 when it did not come up (exit_code() tells how it ended, or kNoExit while it
// still runs). The destructor stops it (SIGTERM, then waits). Owns the child; not thread-safe
// (one thread at a time).
class ServeProcess {
 public:
  // exit_code() while the child runs, or when it never started.
  static constexpr int kNoExit = std::numeric_limits<int>::min();

  explicit ServeProcess(ServeOptions options);
  // The PostgreSQL tests' form: `--no-log` plus `extra`, stdout and stderr into `log_file`,
  // the port file `log_file` + ".port".
  ServeProcess(const std::string& db, const std::string& log_file,
               const std::vector<std::string>& extra = {}, double wait_s = 30);
  ~ServeProcess();
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  // The child's process id (-1 when it could not be spawned); kept after it ended.
  pid_t pid() const { return pid_; }
  bool running() const { return running_; }
  const ServeOptions& options() const { return options_; }

  // SIGTERM and wait; returns exit_code() (0: stopped cleanly). Nothing to do once it ended.
  int Stop();
  // SIGKILL, as a crash (nothing flushed or checkpointed), and wait; returns exit_code().
  int Kill();
  // Stops the server and starts it again on the same port, library and files; the port may be
  // held for a moment, so up to 20 starts 250 ms apart. False when none came up.
  bool Restart();
  // The exit status once the child ended, minus the signal's number when a signal ended it.
  int exit_code() const { return exit_code_; }

 private:
  bool Start(int port);
  int Signal(int signal);

  ServeOptions options_;
  pid_t pid_ = -1;
  bool running_ = false;
  int port_ = 0;
  int exit_code_ = kNoExit;
};

// Spawns `argv` (argv[0] a path) with stdout and stderr sent as ServeOptions says; returns the
// pid, or -1.
pid_t SpawnProcess(const std::vector<std::string>& argv, const std::string& stdout_file,
                   const std::string& stderr_file);

// A waitpid status as an exit code: the exit status, or minus the signal that ended it.
int ExitCodeOf(int wait_status);

}  // namespace bblib::testing
