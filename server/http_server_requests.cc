// The request path of HttpServer (see http_server_impl.h): the checks before the body is read,
// the handler, the logger, and the answers that close their connection.
#include <httplib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/canonical.h"
#include "server/dashboard_routes.h"
#include "server/http_routes.h"
#include "server/http_server_impl.h"
#include "server/plain_request.h"
#include "server/service.h"

// cpp-httplib 0.11.4's reason phrases (the status line it writes), exported by
// libcpp-httplib.so but not declared in its header: the answers bblib writes itself
// (AnswerPlain, RenderDeferred) use the same words.
namespace httplib::detail {
const char* status_message(int status);
}  // namespace httplib::detail

namespace bblib {

namespace {


// The request headers the request path reads, found in one pass over the request's map when
// PreRoute begins. cpp-httplib's map compares names through tolower(3) on every lookup, and a
// request was looked up about 15 times (2 us of an ingest request). Each value is the first of
// its name in the map, as Request::get_header_value gives it; the pointers are into the
// request, which outlives its handlers.
struct KnownHeaders {
  enum Name { kHost, kAuthorization, kTransferEncoding, kContentEncoding, kContentLength,
              kContentType, kConnection, kAcceptEncoding, kCount };
  std::array<const std::string*, kCount> values{};
  int content_lengths = 0;  // how many Content-Length headers

  void Find(const httplib::Headers& headers) {
    values.fill(nullptr);
    content_lengths = 0;
    for (const auto& [name, value] : headers) {
      const std::optional<Name> known = Known(name);
      if (!known) continue;
      if (*known == kContentLength) ++content_lengths;
      if (values[*known] == nullptr) values[*known] = &value;
    }
  }
  const std::string& operator[](Name name) const {
    static const std::string* const kNone = new std::string();
    return values[name] != nullptr ? *values[name] : *kNone;
  }

 private:
  static bool Same(std::string_view a, std::string_view lower) {
    if (a.size() != lower.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const char c = a[i] >= 'A' && a[i] <= 'Z' ? static_cast<char>(a[i] - 'A' + 'a') : a[i];
      if (c != lower[i]) return false;
    }
    return true;
  }
  static std::optional<Name> Known(std::string_view name) {
    static constexpr std::array<std::string_view, kCount> kNames = {
        "host", "authorization", "transfer-encoding", "content-encoding", "content-length",
        "content-type", "connection", "accept-encoding"};
    for (std::size_t i = 0; i < kNames.size(); ++i) {
      if (Same(name, kNames[i])) return static_cast<Name>(i);
    }
    return std::nullopt;
  }
};

// Per-request state from the pre-routing handler to the handler and the logger. cpp-httplib
// serves one request at a time on a worker thread, from headers to logging.
struct RequestState {
  std::chrono::steady_clock::time_point start;
  RouteMatch match;
  KnownHeaders headers;  // of the request, from PreRoute on
  // Set by Admit, cleared by Log: cpp-httplib's own answers (400 for a request it cannot parse,
  // 414) never reach Admit, and must not be logged with the thread's previous request's route.
  bool admitted = false;
};
thread_local RequestState tls_request;

using H = KnownHeaders;
const KnownHeaders& Headers() { return tls_request.headers; }

}  // namespace

// A request answered here, or one whose body cpp-httplib would not read, leaves its body on
// the connection, so its answer ends the connection (CloseConnectionAfterAnswer, ConnectionServer):
// kept alive, the body would be parsed as the next request when it arrives (a 400, or a request
// the body spells, past the Host and token checks that refused this one: request smuggling).
// cpp-httplib 0.11.4 reads the body of a POST and of a DELETE with a Content-Length; a GET, HEAD
// or OPTIONS that declares a body is refused. Requests without a body keep their connection.
httplib::Server::HandlerResponse HttpServer::Impl::PreRoute(const httplib::Request& req,
                                                            httplib::Response& res) {
  using HR = httplib::Server::HandlerResponse;
  RequestHeadersRead();  // what is read from now on is the body (the route's cap bounds it)
  tls_request.headers.Find(req.headers);
  HR outcome = Admit(req, res);
  const std::string& length = Headers()[H::kContentLength];
  // A POST without a length may still be sending a body (cpp-httplib would read it until the
  // connection closes), so it is treated as one that has a body; so is a request whose framing
  // is in doubt (two lengths, a header line cpp-httplib skipped: Admit refuses both).
  const bool no_body = Headers()[H::kTransferEncoding].empty() &&
                       Headers().content_lengths <= 1 && MalformedHeaderSection() == nullptr &&
                       (length == "0" || (length.empty() && req.method != "POST"));
  if (no_body) return outcome;  // nothing is left unread
  if (outcome == HR::Handled) {
    CloseConnectionAfterAnswer();  // also while stopping: never a request smuggled in a body
    return outcome;
  }
  if (req.method != "POST" && req.method != "DELETE") {
    SendError(res, 400, "bad_body",
              req.method + " requests carry no body here (a Content-Length or Transfer-Encoding "
                           "was sent)",
              {{"field", "Content-Length"}});
    CloseConnectionAfterAnswer();
    return HR::Handled;
  }
  return outcome;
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
    const std::string& length = Headers()[H::kContentLength];
    const unsigned long long declared = std::strtoull(length.c_str(), nullptr, 10);
    watch.RequestStarted(req.remote_addr, req.remote_port,
                         static_cast<std::size_t>(std::min<unsigned long long>(
                             declared, import_cap)));  // larger: refused below
  }
  router.MatchInto(req.method, req.path, &tls_request.match);  // reuses the thread's strings
  const RouteMatch& match = tls_request.match;
  // The security headers are added by PostRoute, to every answer written (not to a deferred
  // answer's placeholder: its renderer writes its own).
  if (const char* fault = MalformedHeaderSection()) {
    SendError(res, 400, "bad_request", fault, {});
    return HR::Handled;  // PreRoute ends the connection
  }
  if (!HostAllowed(Headers()[H::kHost], options.host, port, options.allowed_hosts)) {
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
                         : CheckAuth(auth, match.writes, Headers()[H::kAuthorization])) {
    if (failure->http_status == 401) res.set_header("WWW-Authenticate", "Bearer");
    SendError(res, failure->http_status, failure->http_status == 401 ? "unauthorized" : "forbidden",
              failure->status.message(), {});
    return HR::Handled;
  }
  const bool post = req.method == "POST";
  // Two lengths: which one frames the body is ambiguous (RFC 9112 6.3), so neither is used.
  auto failure =
      Headers().content_lengths > 1
          ? std::optional<BodyFailure>(BodyFailure{
                400, Status(StatusCode::kInvalidArgument, "more than one Content-Length header")})
          : CheckBodyFraming(Headers()[H::kTransferEncoding],
                             Headers()[H::kContentEncoding],
                             Headers()[H::kContentLength], match.body_cap, post);
  if (!failure && post) {
    failure = CheckContentType(Headers()[H::kContentType],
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
  // An ingest request is answered from the writer's answer thread after its commit, and this
  // worker goes back to its connection meanwhile (DeferredAnswer).
  std::shared_ptr<DeferredAnswer> answer;
  ReplyLater later;
  // Not for a client that accepts a compressed answer: cpp-httplib compresses the answers it
  // writes (gzip, br), the answer thread writes them as they are ("identity", bblib's C++
  // client's, is deferred).
  if (options.answer_ingest_after_commit && match.route == RouteId::kExperiences &&
      req.method == "POST" && !CompressesFor(Headers()[H::kAcceptEncoding])) {
    answer = std::make_shared<DeferredAnswer>();
    answer->request_says_close = Headers()[H::kConnection] == "close";
    // Whatever happens to the callback (it never runs, or it throws before Complete), the
    // worker is not left waiting: the last copy of `later` abandons an answer not completed.
    struct Guard {
      explicit Guard(std::shared_ptr<DeferredAnswer> a) : answer(std::move(a)) {}
      Guard(const Guard&) = delete;
      Guard& operator=(const Guard&) = delete;
      ~Guard() { answer->Abandon(); }
      std::shared_ptr<DeferredAnswer> answer;
    };
    auto guard = std::make_shared<Guard>(answer);
    later = [this, guard, route = match.pattern, start = tls_request.start,
             bytes_in = req.body.size()](RouteReply reply) {
      guard->answer->Complete(
          [this, reply = std::move(reply), route, start, bytes_in](bool close) {
            return RenderDeferred(reply, close, route, start, bytes_in);
          });
    };
  }
  RouteReply reply = HandleRoute(*service, *metrics, match, req.method, req.body,
                                 [&](const std::string& key) {
                                   return req.has_param(key.c_str())
                                              ? std::optional<std::string>(
                                                    req.get_param_value(key.c_str()))
                                              : std::nullopt;
                                 },
                                 Headers()[H::kContentType],
                                 answer ? &later : nullptr);
  if (reply.deferred) {
    DeferCurrentAnswer(std::move(answer));
    res.status = 200;  // a placeholder, never sent: as little as possible for cpp-httplib to write
    res.headers.clear();
    return;
  }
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
  if (CurrentAnswerDeferred()) {  // logged when it is made (RenderDeferred)
    tls_request.admitted = false;
    return;
  }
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
  LogAnswer(route, req.method, res.status, req.body.size(),
            req.method == "HEAD" ? std::size_t{0} : res.body.size(), seconds);
}

void HttpServer::Impl::LogAnswer(const std::string& route, const std::string& method, int status,
                                 std::size_t bytes_in, std::size_t bytes_out, double seconds) {
  if (metrics != nullptr) metrics->ObserveRequest(route, method, status, seconds);
  if (!options.log_requests) return;
  std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);  // std::gmtime's buffer is shared by the pool's threads
  char when[32];
  std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", &utc);
  std::fprintf(stderr, "ts=%s method=%s route=%s status=%d bytes_in=%zu bytes_out=%zu ms=%.3f\n",
               when, method.empty() ? "-" : method.c_str(), JsonQuote(route).c_str(), status,
               bytes_in, bytes_out, seconds * 1e3);
}

void HttpServer::Impl::OnException(httplib::Response& res) {
  SendError(res, 500, "internal", "internal error", {});
  // It may have come before the body was read (PreRoute): never keep a connection whose
  // request may be left on it.
  CloseConnectionAfterAnswer();
}

// cpp-httplib's own failures (400 for a malformed request or a body cut off, 413 over the
// global cap, 414, 416 for a bad Range ...), which PreRoute never saw or whose body cpp-httplib
// left unread: the connection ends after the answer (what is left of the request on it must not
// be parsed as the next request). Every answer of 400 or more comes here; ours (SendError) have
// a body and keep it.
void HttpServer::Impl::OnError(const httplib::Request&, httplib::Response& res) {
  if (!res.body.empty()) return;  // an answer of ours (SendError): the body was read
  CloseConnectionAfterAnswer();
  if (stopping.load(std::memory_order_acquire) && res.status == 400) {
    // Stop shut the connection's reads down while its request was still arriving.
    res.set_header("Retry-After", "1");
    SendError(res, 503, "unavailable", "the server is shutting down: send the request again", {});
    return;
  }
  if (res.status == 414) {
    SendError(res, 414, "bad_request", "the request line is over 8192 bytes", {});
  } else if (res.status == 416) {
    SendError(res, 416, "bad_request",
              "the Range header cannot be parsed (the API serves no byte ranges)",
              {{"field", "Range"}});
  } else {
    SendError(res, res.status, res.status == 413 ? "too_large" : "bad_request",
              res.status == 413 ? "the body is too large" : "malformed request", {});
  }
}

// cpp-httplib adds "Keep-Alive: timeout, max" to every answer that does not close its
// connection, and "Connection: close" to those that do (the client asked, keep_alive_max); the
// answers whose connection ConnectionServer ends say "Connection: close" alone. While
// connections wait for a worker, one answer per waiting connection ends its connection
// (PoolPressure); an answer that closes anyway counts as one.
void HttpServer::Impl::PostRoute(const httplib::Request&, httplib::Response& res) {
  // The security headers of every answer written: a document route's, or the API's (also for
  // cpp-httplib's own errors, which no route was matched for). Constant names and values
  // without CR or LF: what Response::set_header adds after checking.
  if (!CurrentAnswerDeferred() && res.headers.find("X-Content-Type-Options") == res.headers.end()) {
    const RouteMatch& match = tls_request.match;
    const bool document = tls_request.admitted && match.kind == RouteMatch::Kind::kFound &&
                          IsDocumentRoute(match.route);
    for (const auto& [name, value] : document ? SecurityHeaders() : ApiSecurityHeaders()) {
      res.headers.emplace(name, value);
    }
  }
  if (pressure.waiting() > 0) {
    if (ConnectionClosesAfterAnswer() || res.get_header_value("Connection") == "close") {
      (void)pressure.TakeClose();  // its worker moves on anyway
    } else if (pressure.TakeClose()) {
      CloseConnectionAfterAnswer();
    }
  }
  if (ConnectionClosesAfterAnswer()) {
    res.headers.erase("Keep-Alive");
    // Once: cpp-httplib has set it already when the client or keep_alive_max closes.
    if (res.get_header_value("Connection") != "close") res.set_header("Connection", "close");
  }
}

bool HttpServer::Impl::TakesPlain(std::string_view path) {
  thread_local RouteMatch match;  // the thread's strings, reused
  router.MatchInto("POST", path, &match);
  return match.kind == RouteMatch::Kind::kFound &&
         (match.route == RouteId::kExperiences || match.route == RouteId::kQuery);
}

bool HttpServer::Impl::AnswerPlain(httplib::Request& req, std::size_t body_length,
                                   httplib::Stream& strm, bool close_connection) {
  // What cpp-httplib's process_request and routing do for such a POST: the pre-routing
  // handler; unless it answered, the body by its Content-Length (a body cut off or late is a
  // 400), then the handler registered for "/" (PreRoute set the path to "/"); the exception
  // handler for what they throw.
  httplib::Response res;
  res.version = "HTTP/1.1";
  try {
    if (PreRoute(req, res) == httplib::Server::HandlerResponse::Unhandled) {
      if (ReadBody(strm, body_length, req.body)) {
        Handle(req, res);
      } else {
        res.status = 400;
      }
    }
  } catch (...) {  // cpp-httplib 0.11.4 gives every exception to the exception handler
    OnException(res);
  }
  if (res.status == -1) res.status = 200;
  // write_response_core (with apply_ranges): the error handler for an error; Content-Length
  // (no byte ranges: Admit drops them; no compression: the scanner does not take a client that
  // accepts it); Connection or Keep-Alive; the default Content-Type; the post-routing handler.
  if (res.status >= 400) OnError(req, res);
  if (!res.body.empty()) res.set_header("Content-Length", std::to_string(res.body.size()));
  if (close_connection || Headers()[H::kConnection] == "close") {
    res.set_header("Connection", "close");
  } else {
    res.set_header("Keep-Alive", keep_alive_value);
  }
  if (!res.body.empty() && !res.has_header("Content-Type")) {
    res.set_header("Content-Type", "text/plain");
  }
  if (res.body.empty() && !res.has_header("Content-Length")) res.set_header("Content-Length", "0");
  PostRoute(req, res);
  bool written = true;
  if (!CurrentAnswerDeferred()) {  // a deferred answer's placeholder is not written
    std::string out = AnswerHead(res);
    out += res.body;
    written = strm.write(out.data(), out.size()) >= 0;
  }
  Log(req, res);
  return written;
}

bool HttpServer::Impl::ReadBody(httplib::Stream& strm, std::size_t length, std::string& body) {
  constexpr std::size_t kStep = 64 * 1024;  // the memory grows with what arrives
  body.clear();
  std::size_t got = 0;
  while (got < length) {
    if (body.size() == got) body.resize(std::min(length, got + kStep));
    const ssize_t n = strm.read(body.data() + got, body.size() - got);
    if (n <= 0) return false;
    got += static_cast<std::size_t>(n);
  }
  return true;
}

namespace {

// httplib::detail::ci, the order of cpp-httplib's header map: names compared through tolower.
bool HeaderNameLess(std::string_view a, std::string_view b) {
  return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(),
                                      [](unsigned char x, unsigned char y) {
                                        return std::tolower(x) < std::tolower(y);
                                      });
}

}  // namespace

std::string HttpServer::Impl::RenderDeferred(const RouteReply& reply, bool close,
                                             const std::string& route,
                                             std::chrono::steady_clock::time_point start,
                                             std::size_t bytes_in) {
  const auto log = [&](int status, std::size_t bytes_out) {
    LogAnswer(route, "POST", status, bytes_in, bytes_out,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  constexpr std::size_t kMaxHeaders = 16;
  if (reply.status.ok() && ApiSecurityHeaders().size() + 5 <= kMaxHeaders) {
    // The headers cpp-httplib writes for a route's answer (the API's security headers, CORS,
    // Content-Type, Content-Length, Connection or Keep-Alive), in its map's order, without
    // building the map (the answer thread makes one of these per ingest request).
    const std::string length = std::to_string(reply.body.size());
    std::array<std::pair<std::string_view, std::string_view>, kMaxHeaders> headers;
    std::size_t n = 0;
    for (const auto& [name, value] : ApiSecurityHeaders()) headers[n++] = {name, value};
    if (!options.cors_origin.empty()) {
      headers[n++] = {"Access-Control-Allow-Origin", options.cors_origin};
      headers[n++] = {"Vary", "Origin"};
    }
    headers[n++] = {"Content-Type", reply.content_type};
    headers[n++] = {"Content-Length", length};
    headers[n++] = close ? std::pair<std::string_view, std::string_view>{"Connection", "close"}
                         : std::pair<std::string_view, std::string_view>{"Keep-Alive",
                                                                         keep_alive_value};
    std::sort(headers.begin(), headers.begin() + static_cast<std::ptrdiff_t>(n),
              [](const auto& a, const auto& b) { return HeaderNameLess(a.first, b.first); });
    std::string out;
    out.reserve(320 + reply.body.size());
    out += "HTTP/1.1 ";
    out += std::to_string(reply.http_status);
    out += ' ';
    out += httplib::detail::status_message(reply.http_status);
    out += "\r\n";
    for (std::size_t i = 0; i < n; ++i) {
      out += headers[i].first;
      out += ": ";
      out += headers[i].second;
      out += "\r\n";
    }
    out += "\r\n";
    out += reply.body;
    log(reply.http_status, reply.body.size());
    return out;
  }
  // A refusal (409, 422, 503): its headers through cpp-httplib's map, as SendStatus makes them.
  // (Also a 2xx if the API's security headers ever outgrow the array above.)
  httplib::Response res;
  res.headers = SecurityHeaderMap(false);  // what PostRoute gives an API route
  if (!options.cors_origin.empty()) {
    res.set_header("Access-Control-Allow-Origin", options.cors_origin);
    res.set_header("Vary", "Origin");
  }
  SendStatus(res, reply.status);
  if (close) {
    res.set_header("Connection", "close");
  } else {
    res.set_header("Keep-Alive", keep_alive_value);
  }
  res.set_header("Content-Length", std::to_string(res.body.size()));
  std::string out = AnswerHead(res);
  out += res.body;
  log(res.status, res.body.size());
  return out;
}

std::string HttpServer::Impl::AnswerHead(const httplib::Response& res) {
  std::string out;
  out.reserve(320 + res.body.size());  // the body usually follows in the same string
  out += "HTTP/1.1 ";
  out += std::to_string(res.status);
  out += ' ';
  out += httplib::detail::status_message(res.status);
  out += "\r\n";
  for (const auto& [name, value] : res.headers) {
    out += name;
    out += ": ";
    out += value;
    out += "\r\n";
  }
  out += "\r\n";
  return out;
}

}  // namespace bblib
