// HttpServer::Impl: the state of one HttpServer, shared by its two halves (internal to the
// server library): http_server.cc configures cpp-httplib and runs the lifecycle (Bind, Serve,
// Stop); http_server_requests.cc is the request path (PreRoute's checks before the body, the
// handler, the logger, and the answers that close their connection).
//
// Thread-safety: the members are set up by the constructor and Configure(); afterwards the
// request path runs on the pool's workers (one request per worker at a time) and Stop() on any
// thread, through the atomics and the ConnectionWatch.
#pragma once

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "server/connection_watch.h"
#include "server/http_connection.h"
#include "server/http_answers.h"
#include "server/http_guard.h"
#include "server/http_router.h"
#include "server/http_routes.h"
#include "server/http_server.h"
#include "server/metrics.h"

namespace bblib {

class Service;


struct HttpServer::Impl {
  Service* service;
  Metrics* metrics;
  HttpOptions options;
  std::size_t import_cap;  // the import route's body cap: the larger of the two options
  HttpRouter router;
  AuthConfig auth;  // the tokens, made once
  // Before `server`, so they outlive its worker pool, which points at them.
  PoolPressure pressure;  // connections waiting for a worker, closes owed to them (after options)
  std::atomic<bool> stopping{false};  // Stop() was called
  std::atomic<bool> serve_called{false};    // Serve() began (see there)
  std::atomic<bool> serve_returned{false};  // and returned
  ConnectionWatch watch;
  ConnectionServer server;  // cpp-httplib's parser and handlers, bblib's connection loop
  // The Keep-Alive header's value, as cpp-httplib writes it ("timeout=T, max=M").
  std::string keep_alive_value =
      "timeout=" + std::to_string(options.keep_alive_timeout_s) +
      ", max=" + std::to_string(std::max(1, options.keep_alive_max));
  int port = 0;
  socket_t listen_socket = INVALID_SOCKET;  // recorded by the socket-options hook, before bind

  Impl(Service* s, Metrics* m, HttpOptions o)
      : service(s),
        metrics(m),
        options(std::move(o)),
        import_cap(std::max(options.body_cap, options.import_body_cap)),
        router(options.body_cap, import_cap),
        auth{options.token, options.read_token},
        pressure(std::chrono::milliseconds(std::max(0, options.pool_close_stale_ms))),
        watch(std::chrono::seconds(std::max(0, options.request_timeout_s)),
              std::chrono::seconds(std::max(0, options.keep_alive_timeout_s))),
        server(ConnectionLimits{static_cast<std::size_t>(std::max(1, options.keep_alive_max)),
                                options.keep_alive_timeout_s, options.read_timeout_s,
                                options.write_timeout_s}) {}

  httplib::Server::HandlerResponse PreRoute(const httplib::Request& req, httplib::Response& res);
  httplib::Server::HandlerResponse Admit(const httplib::Request& req, httplib::Response& res);
  void Handle(const httplib::Request& req, httplib::Response& res);
  // cpp-httplib's exception, error and post-routing handlers (AnswerPlain calls them too).
  void OnException(httplib::Response& res);
  void OnError(const httplib::Request& req, httplib::Response& res);
  void PostRoute(const httplib::Request& req, httplib::Response& res);
  // Plain requests read by the connection loop (server/plain_request.h): whether it takes
  // a POST on `path` (the ingest and query routes only), and its answer, as cpp-httplib's
  // process_request makes and writes it for such a request (the tests compare the bytes).
  bool TakesPlain(std::string_view path);
  bool AnswerPlain(httplib::Request& req, std::size_t body_length, httplib::Stream& strm,
                   bool close_connection);
  // `length` bytes of body from `strm` (within the read timeout of each wait); false when the
  // connection ends or times out first.
  static bool ReadBody(httplib::Stream& strm, std::size_t length, std::string& body);
  // The status line and headers of `res`, as cpp-httplib writes them.
  static std::string AnswerHead(const httplib::Response& res);
  void Log(const httplib::Request& req, const httplib::Response& res);
  // The metrics and the log line of one answer (`route`: the matched pattern or "unmatched").
  void LogAnswer(const std::string& route, const std::string& method, int status,
                 std::size_t bytes_in, std::size_t bytes_out, double seconds);
  // A deferred answer's bytes (DeferredAnswer), as cpp-httplib writes a route's answer: the
  // status line, the API's security headers (and CORS), Connection or Keep-Alive by `close`,
  // Content-Length and Content-Type, and the body. Also its metrics and log line.
  std::string RenderDeferred(const RouteReply& reply, bool close, const std::string& route,
                             std::chrono::steady_clock::time_point start, std::size_t bytes_in);
  void Configure();
};

}  // namespace bblib
