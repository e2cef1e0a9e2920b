#include "server/http_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <utility>

#include "server/connection_watch.h"
#include "server/dashboard_routes.h"
#include "server/http_answers.h"
#include "server/http_guard.h"
#include "server/http_server_impl.h"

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

}  // namespace

void HttpServer::Impl::Configure() {
  server.set_tcp_nodelay(true);
  server.set_socket_options([this](socket_t sock) {
    // SO_REUSEADDR (a restart binds while old connections are in TIME_WAIT), and not
    // SO_REUSEPORT, which cpp-httplib's default_socket_options also sets: with it a second
    // server binds the same port and the kernel spreads the connections over both libraries.
    int yes = 1;
    (void)::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    listen_socket = sock;
  });
  // At least one request per connection, as ConnectionServer serves (and the Keep-Alive
  // header of every answer says, ours and cpp-httplib's alike).
  server.set_keep_alive_max_count(static_cast<std::size_t>(std::max(1, options.keep_alive_max)));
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
      [this](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        OnException(res);
      });
  server.set_error_handler(
      [this](const httplib::Request& req, httplib::Response& res) { OnError(req, res); });
  server.set_post_routing_handler(
      [this](const httplib::Request& req, httplib::Response& res) { PostRoute(req, res); });
  server.set_logger(
      [this](const httplib::Request& req, const httplib::Response& res) { Log(req, res); });
  // A deferred answer is sent: its connection's next request gets its clock (as Log does for
  // the answers written by cpp-httplib).
  server.on_deferred_sent = [this](const std::string& ip, int peer_port) {
    watch.Answered(ip, peer_port);
  };
  // The hot routes' plain requests are read by the connection loop (server/plain_request.h).
  if (options.read_plain_requests) {
    server.plain.takes = [this](std::string_view path) { return TakesPlain(path); };
    server.plain.answer = [this](httplib::Request& req, std::size_t body_length,
                                 httplib::Stream& strm, bool close_connection) {
      return AnswerPlain(req, body_length, strm, close_connection);
    };
  }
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
  // It is written into answers' headers: no control bytes (a CR LF would add headers).
  for (char c : o.cors_origin) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return InvalidArgument("the CORS origin holds a control byte", "--cors-origin");
    }
  }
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
  // Answers still being sent get 1 s more at most: a client that does not read its answer
  // loses it instead of holding the stop (each wait for room to send would otherwise take up
  // to the write timeout, as often as the answer needs).
  impl_->server.LimitWrites(std::chrono::steady_clock::now() + std::chrono::seconds(1));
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
