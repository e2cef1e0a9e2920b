#include "server/http_server.h"

#include <httplib.h>
#include <pthread.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string_view>
#include <thread>
#include <utility>

#include "core/canonical.h"
#include "server/connection_watch.h"
#include "server/dashboard_routes.h"
#include "server/http_answers.h"
#include "server/http_guard.h"
#include "server/http_router.h"
#include "server/http_routes.h"
#include "server/metrics.h"
#include "server/service.h"

namespace bblib {


namespace {

// The listening socket's accept-queue length. cpp-httplib 0.11.4 listens with a backlog of 5
// (CPPHTTPLIB_LISTEN_BACKLOG, compiled into libcpp-httplib.so): a burst of new connections (32
// clients starting, or reconnecting together after keep_alive_max requests) overflows it, and the
// kernel resets some of the connections that it completed with SYN cookies after about 1 s; the
// client sees a failed read ("transport error Read") on the first request of the connection.
// Bind() listens again with this backlog (Linux updates a listening socket's backlog in place;
// net.core.somaxconn caps it). See docs/server.md.
constexpr int kListenBacklog = 1024;


// Per-request state from the pre-routing handler to the handler and the logger. cpp-httplib
// serves one request at a time on a worker thread, from headers to logging.
struct RequestState {
  std::chrono::steady_clock::time_point start;
  RouteMatch match;
  // Set by Admit, cleared by Log: cpp-httplib's own answers (400 for a request it cannot parse,
  // 414) never reach Admit, and must not be logged with the thread's previous request's route.
  bool admitted = false;
  // This answer's body is in CloseAfterAnswer's content provider, counted in closing_answers
  // (released by Log: cpp-httplib 0.11.4 logs every answer it wrote or tried to; were one ever
  // not logged, its count would only make Stop wait its 500 ms).
  bool closing = false;
};
thread_local RequestState tls_request;

// The names of the request headers read per request, made once (Request::get_header_value
// takes a std::string key and returns a copy of the value).
struct HeaderNames {
  std::string host = "Host";
  std::string authorization = "Authorization";
  std::string transfer_encoding = "Transfer-Encoding";
  std::string content_encoding = "Content-Encoding";
  std::string content_length = "Content-Length";
  std::string content_type = "Content-Type";
  std::string none;  // the value of an absent header
};
const HeaderNames& Names() {
  static const HeaderNames names;
  return names;
}

const std::string& HeaderValue(const httplib::Request& req, const std::string& key) {
  auto it = req.headers.lower_bound(key);
  if (it == req.headers.end() || req.headers.key_comp()(key, it->first)) return Names().none;
  return it->second;
}

}  // namespace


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
  // Answers whose body is in a content provider (CloseAfterAnswer) and not yet written:
  // cpp-httplib writes no provider's body once the listening socket is closed, so Stop waits
  // for them before it closes it (TryCloseAfterAnswer, Stop; seq_cst with `stopping`).
  std::atomic<int> closing_answers{0};
  ConnectionWatch watch;
  httplib::Server server;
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
              std::chrono::seconds(std::max(0, options.keep_alive_timeout_s))) {}

  httplib::Server::HandlerResponse PreRoute(const httplib::Request& req, httplib::Response& res);
  bool TryCloseAfterAnswer(httplib::Response& res);
  void MustCloseAfterAnswer(httplib::Response& res);
  void ReleaseClose();
  httplib::Server::HandlerResponse Admit(const httplib::Request& req, httplib::Response& res);
  void Handle(const httplib::Request& req, httplib::Response& res);
  void Log(const httplib::Request& req, const httplib::Response& res);
  void Configure();
};

// A request answered here leaves its body unread on the connection, so the answer must end
// the connection: kept alive, cpp-httplib would parse the body as the next request when it
// arrives (a 400, or a request the body spells, past the Host and token checks that refused
// this one). cpp-httplib 0.11.4 decides to keep a connection before routing, from the request's
// headers only, and closes it when writing an answer fails. So the answer is sent by a content
// provider that writes all of it and then reports failure: the client gets the whole answer,
// with "Connection: close", and the server closes the socket after it. Requests without a body
// keep their connection.
httplib::Server::HandlerResponse HttpServer::Impl::PreRoute(const httplib::Request& req,
                                                            httplib::Response& res) {
  using HR = httplib::Server::HandlerResponse;
  HR outcome = Admit(req, res);
  if (outcome != HR::Handled || res.body.empty()) return outcome;
  const std::string& length = HeaderValue(req, Names().content_length);
  // A POST without a length may still be sending a body (cpp-httplib would read it until the
  // connection closes), so it is treated as one that has a body.
  const bool no_body = HeaderValue(req, Names().transfer_encoding).empty() &&
                       (length == "0" || (length.empty() && req.method != "POST"));
  if (no_body) return outcome;  // nothing is left unread
  // The unread body must never be parsed as the next request: closed even while stopping.
  MustCloseAfterAnswer(res);
  return outcome;
}

// An optional close (PoolPressure): CloseAfterAnswer unless Stop began; counted until Log (Stop
// waits for the count). The increment comes before the look at `stopping` and Stop stores
// `stopping` before it looks at the count (both seq_cst): either Stop sees this answer and
// waits for it, or this answer sees Stop and keeps its plain body (the connection's reads are
// shut down after it, or its keep-alive loop ends with the listening socket).
bool HttpServer::Impl::TryCloseAfterAnswer(httplib::Response& res) {
  closing_answers.fetch_add(1, std::memory_order_seq_cst);
  if (stopping.load(std::memory_order_seq_cst)) {
    closing_answers.fetch_sub(1, std::memory_order_seq_cst);
    return false;
  }
  tls_request.closing = true;
  CloseAfterAnswer(res);
  return true;
}

// A close the connection needs (a body left unread: PreRoute's refusals, cpp-httplib's 414):
// always, also while stopping; counted like the optional ones so Stop waits for its body. One
// made after Stop's wait may lose its body to the closed listening socket (cpp-httplib writes
// no provider body then), but its connection still closes: never a request smuggled in a body.
void HttpServer::Impl::MustCloseAfterAnswer(httplib::Response& res) {
  closing_answers.fetch_add(1, std::memory_order_seq_cst);
  tls_request.closing = true;
  CloseAfterAnswer(res);
}

void HttpServer::Impl::ReleaseClose() {
  if (!tls_request.closing) return;
  tls_request.closing = false;
  closing_answers.fetch_sub(1, std::memory_order_seq_cst);
}

// The checks before the body is read; Handled with the answer in `res` when one fails.
httplib::Server::HandlerResponse HttpServer::Impl::Admit(const httplib::Request& req,
                                                         httplib::Response& res) {
  using HR = httplib::Server::HandlerResponse;
  tls_request.start = std::chrono::steady_clock::now();
  tls_request.admitted = true;
  // The API serves no byte ranges. cpp-httplib would apply a Range header to any answer (206),
  // and to a content provider's declared length rather than to the answer.
  const_cast<httplib::Request&>(req).ranges.clear();
  {
    const std::string& length = HeaderValue(req, Names().content_length);
    const unsigned long long declared = std::strtoull(length.c_str(), nullptr, 10);
    watch.RequestStarted(req.remote_addr, req.remote_port,
                         static_cast<std::size_t>(std::min<unsigned long long>(
                             declared, import_cap)));  // larger: refused below
  }
  router.MatchInto(req.method, req.path, &tls_request.match);  // reuses the thread's strings
  const RouteMatch& match = tls_request.match;
  // Constant names and values without CR or LF: what Response::set_header adds after checking.
  // The response has no header yet (cpp-httplib adds its own when it writes the response).
  const bool document = match.kind == RouteMatch::Kind::kFound && IsDocumentRoute(match.route);
  if (res.headers.empty()) {
    res.headers = SecurityHeaderMap(document);
  } else {
    for (const auto& [name, value] : document ? SecurityHeaders() : ApiSecurityHeaders()) {
      res.headers.emplace(name, value);
    }
  }
  if (!HostAllowed(HeaderValue(req, Names().host), options.host, port, options.allowed_hosts)) {
    SendError(res, 403, "forbidden_host",
              "the Host header does not name this server (DNS rebinding protection; "
              "--allow-host adds a name)",
              {});
    return HR::Handled;
  }
  if (!options.cors_origin.empty()) {
    res.set_header("Access-Control-Allow-Origin", options.cors_origin);
    res.set_header("Vary", "Origin");
    if (req.method == "OPTIONS") {
      res.set_header("Access-Control-Allow-Methods", "GET, POST, DELETE");
      res.set_header("Access-Control-Allow-Headers", "Authorization, Content-Type");
      res.status = 204;
      return HR::Handled;
    }
  }
  if (match.kind == RouteMatch::Kind::kNoPath) {
    SendError(res, 404, "not_found", "no such route: " + req.path, {});
    return HR::Handled;
  }
  if (match.kind == RouteMatch::Kind::kWrongMethod) {
    res.set_header("Allow", match.allowed);
    SendError(res, 405, "method_not_allowed",
              req.method + " is not allowed here (allowed: " + match.allowed + ")", {});
    return HR::Handled;
  }
  if (options.read_only && match.writes) {
    SendError(res, 403, "read_only", "this server is read-only (--read-only)", {});
    return HR::Handled;
  }
  if (auto failure = match.public_asset
                         ? std::nullopt
                         : CheckAuth(auth, match.writes, HeaderValue(req, Names().authorization))) {
    if (failure->http_status == 401) res.set_header("WWW-Authenticate", "Bearer");
    SendError(res, failure->http_status, failure->http_status == 401 ? "unauthorized" : "forbidden",
              failure->status.message(), {});
    return HR::Handled;
  }
  const bool post = req.method == "POST";
  auto failure = CheckBodyFraming(HeaderValue(req, Names().transfer_encoding),
                                  HeaderValue(req, Names().content_encoding),
                                  HeaderValue(req, Names().content_length), match.body_cap, post);
  if (!failure && post) {
    failure = CheckContentType(HeaderValue(req, Names().content_type),
                               match.route == RouteId::kImport);
  }
  if (failure) {
    SendError(res, failure->http_status, failure->http_status == 413 ? "too_large" : "bad_body",
              failure->status.message(), {});
    return HR::Handled;  // PreRoute closes the connection: the body is not read
  }
  // The route is known: cpp-httplib now reads the body and picks the handler by matching the
  // path against each registered regex. Ours is one handler for every path, and
  // std::regex_match(".*") costs about 33 ns per character (1.1 us for
  // /v1/casebases/hexapod/experiences), so the handlers are registered for "/" and the path is
  // set to "/" here: the match is then about 0.1 us. cpp-httplib 0.11.4 reads req.path after
  // this handler only to match it (no mount points are set), and `req` is its non-const local
  // object; Handle and Log use the route matched above, never req.path.
  const_cast<httplib::Request&>(req).path.assign(1, '/');
  return HR::Unhandled;
}

void HttpServer::Impl::Handle(const httplib::Request& req, httplib::Response& res) {
  // The body is read: no deadline while the server works. Once Stop began, nothing new starts
  // (this connection's reads may be shut down already, and then the answer is not delivered).
  if (!watch.Handling()) {
    res.set_header("Retry-After", "1");
    SendError(res, 503, "unavailable", "the server is shutting down: send the request again", {});
    return;
  }
  const RouteMatch& match = tls_request.match;
  if (match.kind != RouteMatch::Kind::kFound) {  // PreRoute answers those itself
    SendError(res, 404, "not_found", "no such route", {});
    return;
  }
  RouteReply reply = HandleRoute(*service, *metrics, match, req.method, req.body,
                                 [&](const std::string& key) {
                                   return req.has_param(key.c_str())
                                              ? std::optional<std::string>(
                                                    req.get_param_value(key.c_str()))
                                              : std::nullopt;
                                 },
                                 HeaderValue(req, Names().content_type));
  if (!reply.status.ok()) {
    SendStatus(res, reply.status);
    return;
  }
  res.status = reply.http_status;
  // What Response::set_content does, without copying the body (a 3 KB answer per query).
  res.body = std::move(reply.body);
  res.headers.erase("Content-Type");
  res.set_header("Content-Type", reply.content_type);
}

void HttpServer::Impl::Log(const httplib::Request& req, const httplib::Response& res) {
  ReleaseClose();  // the answer is written (cpp-httplib logs after the body)
  watch.Answered(req.remote_addr, req.remote_port);  // the next request's clock starts
  // cpp-httplib's own answers were never admitted: no route, and no start time (0 s).
  const bool admitted = tls_request.admitted;
  tls_request.admitted = false;
  double seconds = admitted ? std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                            tls_request.start)
                                  .count()
                            : 0.0;
  const RouteMatch& match = tls_request.match;
  static const std::string* const kUnmatched = new std::string("unmatched");
  const std::string& route =
      admitted && match.kind == RouteMatch::Kind::kFound ? match.pattern : *kUnmatched;
  if (metrics != nullptr) metrics->ObserveRequest(route, req.method, res.status, seconds);
  if (!options.log_requests) return;
  std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);  // std::gmtime's buffer is shared by the pool's threads
  char when[32];
  std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", &utc);
  std::fprintf(stderr, "ts=%s method=%s route=%s status=%d bytes_in=%zu bytes_out=%zu ms=%.3f\n",
               when, req.method.empty() ? "-" : req.method.c_str(), JsonQuote(route).c_str(),
               res.status, req.body.size(), BytesOut(res), seconds * 1e3);
}

void HttpServer::Impl::Configure() {
  server.set_tcp_nodelay(true);
  server.set_socket_options([this](socket_t sock) {
    httplib::default_socket_options(sock);  // what cpp-httplib does without a hook
    listen_socket = sock;
  });
  server.set_keep_alive_max_count(static_cast<std::size_t>(options.keep_alive_max));
  server.set_keep_alive_timeout(options.keep_alive_timeout_s);
  server.set_read_timeout(options.read_timeout_s, 0);
  server.set_write_timeout(options.write_timeout_s, 0);
  // A global guard above every route's cap; the pre-routing handler enforces the route's own.
  server.set_payload_max_length(import_cap + 1);
  std::size_t threads = options.threads;
  server.new_task_queue = [this, threads] {
    return new NamedThreadPool(threads, &pressure, &watch);
  };
  server.set_pre_routing_handler(
      [this](const httplib::Request& req, httplib::Response& res) { return PreRoute(req, res); });
  auto handler = [this](const httplib::Request& req, httplib::Response& res) { Handle(req, res); };
  // PreRoute has matched the route and set the path to "/" (see there).
  server.Get("/", handler);
  server.Post("/", handler);
  server.Delete("/", handler);
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        SendError(res, 500, "internal", "internal error", {});
      });
  server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    // cpp-httplib's own failures (400 for a malformed request, 413 over the global cap ...),
    // which PreRoute never saw: the security headers too. PreRoute's answers that close the
    // connection have their body in a content provider.
    if (res.headers.find("X-Content-Type-Options") == res.headers.end()) {
      for (const auto& [name, value] : ApiSecurityHeaders()) res.headers.emplace(name, value);
    }
    // cpp-httplib's 414 (a request line over 8192 bytes) reads the headers but leaves a body
    // unread on the connection, and keeps the connection: closed after the answer, as PreRoute's
    // refusals are (the body would otherwise be parsed as the next request).
    if (res.status == 414 && res.body.empty() && !res.content_provider_) {
      SendError(res, 414, "bad_request", "the request line is over 8192 bytes", {});
      MustCloseAfterAnswer(res);
      return;
    }
    if (res.body.empty() && !res.content_provider_) {
      SendError(res, res.status, res.status == 413 ? "too_large" : "bad_request",
                res.status == 413 ? "the body is too large" : "malformed request", {});
    }
    (void)req;
  });
  // cpp-httplib adds "Keep-Alive: timeout, max" to every answer that does not close its
  // connection, and "Connection: close" to those that do (the client asked, keep_alive_max);
  // PreRoute's answers that close the connection say "Connection: close" alone.
  // While connections wait for a worker, one answer per waiting connection ends its connection
  // (PoolPressure); an answer that closes anyway counts as one.
  server.set_post_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (pressure.waiting() > 0 && !stopping.load(std::memory_order_acquire)) {
      if (res.get_header_value("Connection") == "close") {
        (void)pressure.TakeClose();  // its worker moves on anyway
      } else if (!res.content_provider_ && !res.body.empty() && req.method != "HEAD" &&
                 pressure.TakeClose()) {
        (void)TryCloseAfterAnswer(res);
      }
    }
    if (res.content_provider_ && res.get_header_value("Connection") == "close") {
      res.headers.erase("Keep-Alive");
    }
  });
  server.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { Log(req, res); });
}

HttpServer::HttpServer(Service* service, Metrics* metrics, HttpOptions options)
    : impl_(std::make_unique<Impl>(service, metrics, std::move(options))) {
  impl_->Configure();
}

HttpServer::~HttpServer() { Stop(); }

Result<int> HttpServer::Bind() {
  const auto& o = impl_->options;
  if (!IsLoopbackHost(o.host) && o.token.empty()) {
    return FailedPrecondition("binding " + o.host +
                              " (not loopback) needs --token so that writes are protected");
  }
  if (o.port < 0 || o.port > 65535) return InvalidArgument("port out of range", "--port");
  if (o.body_cap == 0) return InvalidArgument("the body cap must be at least 1 byte", "--max-body");
  int port = o.port == 0 ? impl_->server.bind_to_any_port(o.host)
                         : (impl_->server.bind_to_port(o.host, o.port) ? o.port : -1);
  if (port < 0) {
    return Status(StatusCode::kUnavailable,
                  "cannot listen on " + o.host + ":" + std::to_string(o.port));
  }
  // The accept queue beyond cpp-httplib's 5 (see kListenBacklog).
  if (impl_->listen_socket == INVALID_SOCKET ||
      ::listen(impl_->listen_socket, kListenBacklog) != 0) {
    return Status(StatusCode::kUnavailable,
                  "cannot listen on " + o.host + ":" + std::to_string(port) + " with a backlog of " +
                      std::to_string(kListenBacklog));
  }
  impl_->port = port;
  return port;
}

Status HttpServer::Serve() {
  // A Stop that came first (a SIGTERM right after the bind) is not lost: cpp-httplib's stop()
  // does nothing before listen_after_bind has started. Either Stop sees `serve_called` and
  // waits until the server listens (or Serve returned), or Serve sees `stopping` (seq_cst).
  impl_->serve_called.store(true, std::memory_order_seq_cst);
  if (impl_->stopping.load(std::memory_order_seq_cst)) {
    impl_->serve_returned.store(true);
    return Status::Ok();
  }
  impl_->watch.Start(impl_->port);
  const bool listened = impl_->server.listen_after_bind();
  impl_->serve_returned.store(true);
  if (!listened) return Status(StatusCode::kUnavailable, "the listening socket failed");
  return Status::Ok();
}

void HttpServer::Stop() {
  impl_->stopping.store(true, std::memory_order_seq_cst);
  impl_->watch.CloseHandlers();  // from now on a request gets a 503, nothing of it done
  if (impl_->serve_called.load(std::memory_order_seq_cst)) {  // it listens now or very soon
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (!impl_->server.is_running() && !impl_->serve_returned.load() &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  const bool running = impl_->server.is_running();
  // Answers whose body is in a content provider are written first: cpp-httplib writes no
  // provider's body after the listening socket is closed, so they would end after their
  // headers. Bounded (a client that does not read its answer must not hold the stop).
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (impl_->closing_answers.load(std::memory_order_seq_cst) > 0 &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (running) impl_->server.stop();  // closes the listening socket: nothing new is accepted
  impl_->watch.Stop();
  // No handler starts from now on, and every accepted connection whose worker is not in a
  // handler has its receiving side shut down: workers waiting in recv for up to the read
  // timeout (a request cut off after its headers) or the keep-alive timeout end at once, while
  // requests being handled keep their connection and are answered (ConnectionWatch).
  if (running && impl_->port > 0) impl_->watch.CloseForStop(impl_->port);
}

bool HttpServer::running() const { return impl_->server.is_running(); }

}  // namespace bblib
