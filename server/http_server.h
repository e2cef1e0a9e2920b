// HttpServer: the HTTP/JSON adapter of SPEC section 5 on cpp-httplib. It routes requests to the
// Service, maps Status codes to HTTP statuses in one table, and enforces what can be checked
// from the headers before a body is read (route, method, token, Host, body framing and cap).
// Every response, errors included, is JSON with the one error body; no internal text leaks.
//
// Thread-safety: Serve() blocks on the calling thread and handles requests on a pool of
// `threads` workers; Stop() may be called from any thread (a signal watcher) and makes Serve()
// return after in-flight requests finish.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"

namespace bblib {

class Metrics;
class Service;

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: an OS-chosen port
  std::size_t threads = 8;
  std::string token;       // writes
  std::string read_token;  // reads
  std::vector<std::string> allowed_hosts;  // further Host header values to accept
  std::string cors_origin;                 // empty: no CORS headers
  // Every route's body cap (--max-body), checked from Content-Length before the body is read
  // (413); import takes import_body_cap, or body_cap when that is larger. Bind() refuses 0.
  std::size_t body_cap = 8u << 20;
  std::size_t import_body_cap = 256u << 20;
  int keep_alive_max = 100;
  // Idle keep-alive connections hold a worker; a short timeout keeps shutdown under 2 s.
  int keep_alive_timeout_s = 1;
  int read_timeout_s = 5;   // per recv (cpp-httplib)
  int write_timeout_s = 5;  // per send
  // A request's headers and body must arrive within this of the connection's previous answer
  // (plus 1 s per MiB of declared body, plus keep_alive_timeout_s: the idle wait for a next
  // request is not counted), or the connection is cut (ConnectionWatch: slow clients cannot
  // hold the pool). 0 disables.
  int request_timeout_s = 30;
  // While connections wait for a worker, one answer per waiting connection closes its
  // connection; a close whose worker has not moved on after this (a large answer to a slow
  // reader) lets another answer close (PoolPressure, server/http_answers.h).
  int pool_close_stale_ms = 250;
  bool log_requests = true;
  bool read_only = false;  // writes get 403 (the service refuses them too)
  // POST .../experiences is answered from the writer's answer thread once its commit is done,
  // while its worker goes back to the connection (DeferredAnswer, docs/server.md "Answers
  // from the answer thread"). false: the worker waits for the commit and cpp-httplib writes
  // the answer, as every other route (the tests compare the two byte for byte).
  bool answer_ingest_after_commit = true;
  // The ingest and query routes' plain requests (small, whole in one read, the plainest
  // headers) are read by bblib's connection loop instead of cpp-httplib's parser, and answered
  // by the same handlers with the same bytes (server/plain_request.h, docs/server.md "Plain
  // requests"). false: cpp-httplib reads every request (the tests compare the two).
  bool read_plain_requests = true;
};

// Maps a Status code to its HTTP status (the one table).
int HttpStatusFor(StatusCode code);

class HttpServer {
 public:
  HttpServer(Service* service, Metrics* metrics, HttpOptions options);
  ~HttpServer();

  // Checks the options (a non-loopback host needs a token) and binds; returns the bound port.
  Result<int> Bind();
  // Serves until Stop(); returns an error when listening fails.
  Status Serve();
  void Stop();
  bool running() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bblib
