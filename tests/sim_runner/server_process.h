// The sim runner's tests against a real server: where the binaries of this build are
// (BBLIB_BIN_DIR), the options for `bblib serve` as a child process (testing::ServeProcess:
// stopped with SIGTERM when destroyed, killed with SIGKILL by Kill(), a crash, started again on
// the same port and file by Restart()), and the experience count a server reports.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "clients/cpp/client.h"
#include "tests/testing/serve_process.h"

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

// The sim tests' server on the library file `db`: `--no-log`, an OS-chosen port (kept by a
// Restart()), the port file db + ".port", stdout and stderr this process's own, 10 s to start.
inline testing::ServeOptions ServerOptions(const std::string& db) {
  testing::ServeOptions options;
  options.db = db;
  options.no_log = true;
  options.stdout_file = "";
  options.wait_s = 10;
  return options;
}

}  // namespace bblib::sim::test_server
