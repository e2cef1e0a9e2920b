// `bblib serve`: opens the library, starts the HTTP server, prints where it listens, and runs
// until SIGTERM or SIGINT; then it stops accepting, lets in-flight requests finish, commits
// what is queued, checkpoints the WAL and returns 0 (well within 2 s).
#pragma once

#include <string>

#include "server/http_server.h"
#include "server/service.h"

namespace bblib {

struct ServeOptions {
  ServiceOptions service;
  HttpOptions http;
  // Written with the bound port once listening (tests use it with --port 0).
  std::string port_file;
};

int RunServe(const ServeOptions& options);

}  // namespace bblib
