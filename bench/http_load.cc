#include "bench/http_load.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

namespace bblib::bench {

void PrintLoadRow(const char* name, const LoadResult& r, int width) {
  std::printf("  %-*s %9.0f req/s  p50 %7.3f ms  p99 %7.3f ms  (%llu requests, %llu errors)\n",
              width, name, r.requests_per_second, r.p50_ms, r.p99_ms,
              static_cast<unsigned long long>(r.requests),
              static_cast<unsigned long long>(r.errors));
  if (r.errors > 0) std::printf("    first error: %.200s\n", r.first_error.c_str());
}

double Quantile(std::vector<double>& samples, double q) {
  if (samples.empty()) return 0;
  std::sort(samples.begin(), samples.end());
  // Nearest rank: the ceil(q * n)-th smallest sample.
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
  return samples[std::clamp<std::size_t>(rank, 1, samples.size()) - 1];
}

namespace {

// LoadSpec::Client::kRaw: one keep-alive connection on a plain socket. Exchange() sends a
// complete request in one send() and reads one response (status line, headers up to the blank
// line, Content-Length bytes of body); it reconnects after "Connection: close" or a failure.
class RawConnection {
 public:
  explicit RawConnection(int port) : port_(port) {}
  ~RawConnection() { Close(); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  // The response's status, or 0 with `*error` on a transport failure; `*close` when the server
  // ends the connection after it.
  int Exchange(const std::string& request, bool* close, std::string* error) {
    *close = false;
    if (fd_ < 0 && !Connect(error)) return 0;
    for (std::size_t sent = 0; sent < request.size();) {
      ssize_t n = ::send(fd_, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return Fail("send", error);
      sent += static_cast<std::size_t>(n);
    }
    buffer_.clear();
    std::size_t header_end = std::string::npos;
    while ((header_end = buffer_.find("\r\n\r\n")) == std::string::npos) {
      if (!Receive()) return Fail("recv (headers)", error);
    }
    if (buffer_.size() < 12 || buffer_.compare(0, 5, "HTTP/") != 0) return Fail("status line", error);
    const int status = std::atoi(buffer_.c_str() + 9);
    std::size_t length = 0;
    for (std::size_t line = buffer_.find("\r\n") + 2; line < header_end;) {
      std::size_t eol = buffer_.find("\r\n", line);
      const char* text = buffer_.c_str() + line;
      if (::strncasecmp(text, "Content-Length:", 15) == 0) {
        length = static_cast<std::size_t>(std::strtoull(text + 15, nullptr, 10));
      } else if (::strncasecmp(text, "Connection:", 11) == 0) {
        *close = std::string_view(text + 11, eol - line - 11).find("close") != std::string::npos;
      }
      line = eol + 2;
    }
    while (buffer_.size() < header_end + 4 + length) {
      if (!Receive()) return Fail("recv (body)", error);
    }
    if (*close) Close();
    return status;
  }

 private:
  bool Connect(std::string* error) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return Fail("socket", error) != 0;
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    timeval timeout{10, 0};  // the httplib client's read timeout
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port_));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
      return Fail("connect", error) != 0;
    }
    return true;
  }
  bool Receive() {
    char chunk[16384];
    ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
    if (n <= 0) return false;
    buffer_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }
  int Fail(const char* what, std::string* error) {
    *error = std::string("transport error ") + what;
    Close();
    return 0;
  }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  int port_;
  int fd_ = -1;
  std::string buffer_;
};

// The bytes of one request for RawConnection: the headers a server needs, then the body.
std::string RawRequest(const LoadSpec& spec, const std::string& body) {
  std::string host = "127.0.0.1:" + std::to_string(spec.port);
  if (!spec.body) return "GET " + spec.path + " HTTP/1.1\r\nHost: " + host + "\r\n\r\n";
  return "POST " + spec.path + " HTTP/1.1\r\nHost: " + host +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n\r\n" + body;
}

}  // namespace

LoadResult RunLoad(const LoadSpec& spec) {
  using Clock = std::chrono::steady_clock;
  std::mutex mutex;
  LoadResult result;
  std::vector<double> latencies_ms;
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + spec.duration;
  Clock::time_point last_answer = start;
  std::vector<std::thread> threads;
  for (int c = 0; c < spec.connections; ++c) {
    threads.emplace_back([&, c] {
      const bool raw = spec.client == LoadSpec::Client::kRaw;
      RawConnection connection(spec.port);
      httplib::Client client("127.0.0.1", spec.port);
      client.set_keep_alive(true);
      client.set_tcp_nodelay(true);
      client.set_read_timeout(10, 0);
      std::vector<double> mine;
      std::uint64_t errors = 0;
      std::string first_error;
      Clock::time_point end = start;
      // Requests sent on the current connection: cpp-httplib opens a new one after a response
      // saying "Connection: close" (the server's keep_alive_max-th) and after a failure.
      std::uint64_t on_connection = 0;
      for (std::uint64_t seq = 0; seq < spec.max_requests_per_connection; ++seq) {
        if (Clock::now() >= deadline) break;
        std::string body = spec.body ? spec.body(c, seq) : std::string();
        if (raw) {
          const std::string request = RawRequest(spec, body);
          bool close = false;
          std::string error;
          Clock::time_point sent = Clock::now();
          const int status = connection.Exchange(request, &close, &error);
          end = Clock::now();
          if (status < 200 || status >= 300) {
            ++errors;
            if (first_error.empty()) first_error = status == 0 ? error : std::to_string(status);
            continue;
          }
          mine.push_back(std::chrono::duration<double, std::milli>(end - sent).count());
          continue;
        }
        Clock::time_point sent = Clock::now();
        auto response = spec.body ? client.Post(spec.path.c_str(), body, "application/json")
                                  : client.Get(spec.path.c_str());
        end = Clock::now();
        ++on_connection;
        if (!response || response->status < 200 || response->status >= 300) {
          ++errors;
          if (first_error.empty()) {
            char where[96];
            std::snprintf(where, sizeof(where), " (request %llu on its connection, %.1f ms)",
                          static_cast<unsigned long long>(on_connection),
                          std::chrono::duration<double, std::milli>(end - sent).count());
            first_error = response
                              ? std::to_string(response->status) + " " + response->body
                              : "transport error " + httplib::to_string(response.error()) + where;
          }
          if (!response) on_connection = 0;
          continue;
        }
        if (response->get_header_value("Connection") == "close") on_connection = 0;
        mine.push_back(std::chrono::duration<double, std::milli>(end - sent).count());
      }
      std::lock_guard lock(mutex);
      latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
      result.errors += errors;
      if (result.first_error.empty()) result.first_error = first_error;
      last_answer = std::max(last_answer, end);
    });
  }
  for (auto& thread : threads) thread.join();
  result.requests = latencies_ms.size();
  result.seconds = std::chrono::duration<double>(last_answer - start).count();
  result.requests_per_second =
      result.seconds > 0 ? static_cast<double>(result.requests) / result.seconds : 0;
  result.p50_ms = Quantile(latencies_ms, 0.50);
  result.p99_ms = Quantile(latencies_ms, 0.99);
  return result;
}

EchoServer::EchoServer(std::size_t threads, int keep_alive_max, int keep_alive_timeout_s) {
  server_.set_tcp_nodelay(true);
  server_.set_keep_alive_max_count(static_cast<std::size_t>(keep_alive_max));
  server_.set_keep_alive_timeout(keep_alive_timeout_s);
  server_.set_read_timeout(5, 0);
  server_.set_write_timeout(5, 0);
  server_.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_.Post("/echo", [](const httplib::Request& req, httplib::Response& res) {
    res.set_content(req.body, "application/json");
  });
  // The accept queue of server/http_server.cc's Bind(): cpp-httplib's own backlog of 5 overflows
  // when the clients connect together, and the kernel resets some of those connections.
  socket_t listen_socket = INVALID_SOCKET;
  server_.set_socket_options([&listen_socket](socket_t sock) {
    httplib::default_socket_options(sock);
    listen_socket = sock;
  });
  port_ = server_.bind_to_any_port("127.0.0.1");
  if (port_ > 0 &&
      (listen_socket == INVALID_SOCKET || ::listen(listen_socket, kListenBacklog) != 0)) {
    std::fprintf(stderr, "echo server: cannot raise the listen backlog to %d\n", kListenBacklog);
  }
  thread_ = std::thread([this] { server_.listen_after_bind(); });
  for (int i = 0; i < 500 && !server_.is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

EchoServer::~EchoServer() {
  server_.stop();
  if (thread_.joinable()) thread_.join();
}

FsyncTime MeasureFsync(const std::string& dir, int count) {
  std::string path = dir + "/fsync_probe.bin";
  int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_TRUNC, 0644);
  FsyncTime out;
  if (fd < 0) return out;
  std::vector<char> block(4096, 'x');
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> samples;
    for (int i = 0; i < count; ++i) {
      // Append like a WAL does, so every sync has new data and metadata to write.
      if (::write(fd, block.data(), block.size()) != static_cast<ssize_t>(block.size())) break;
      auto start = std::chrono::steady_clock::now();
      int rc = pass == 0 ? ::fsync(fd) : ::fdatasync(fd);
      auto end = std::chrono::steady_clock::now();
      if (rc != 0) break;
      samples.push_back(std::chrono::duration<double, std::milli>(end - start).count());
    }
    (pass == 0 ? out.fsync_ms : out.fdatasync_ms) = Quantile(samples, 0.5);
  }
  ::close(fd);
  ::unlink(path.c_str());
  return out;
}

}  // namespace bblib::bench
