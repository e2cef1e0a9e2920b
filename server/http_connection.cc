#include "server/http_connection.h"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <limits>
#include <string>

namespace bblib {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::int64_t kNoDeadline = std::numeric_limits<std::int64_t>::max();

thread_local bool tls_close_after_answer = false;
thread_local bool tls_reading_headers = false;  // the current request's headers are not read yet

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// The numeric host and port of a socket address, as cpp-httplib spells them (getnameinfo with
// NI_NUMERICHOST: ConnectionWatch matches the peer by this text).
void AddressText(const sockaddr_storage& addr, socklen_t length, std::string& ip, int& port) {
  ip.clear();
  port = 0;
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
  } else {
    return;
  }
  std::array<char, NI_MAXHOST> host{};
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&addr), length, host.data(), host.size(),
                    nullptr, 0, NI_NUMERICHOST) == 0) {
    ip = host.data();
  }
}

// The accepted socket of one connection, for all its requests. Reads are buffered (cpp-httplib
// reads a request line and headers a byte at a time); writes are gathered until the answer is
// complete (Flush), or sent at once when they are large.
class Connection final : public httplib::Stream {
 public:
  Connection(socket_t sock, const ConnectionLimits& limits,
             const std::atomic<std::int64_t>* write_deadline_ns)
      : sock_(sock), limits_(limits), write_deadline_ns_(write_deadline_ns) {
    sockaddr_storage addr{};
    socklen_t length = sizeof(addr);
    if (::getpeername(sock, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
      AddressText(addr, length, remote_ip_, remote_port_);
    }
    length = sizeof(addr);
    if (::getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
      AddressText(addr, length, local_ip_, local_port_);
    }
  }

  bool is_readable() const override {
    if (!Flush()) return false;
    return in_begin_ < in_end_ || Wait(POLLIN, limits_.read_timeout_s * 1000LL);
  }
  bool is_writable() const override { return WaitForRoom(); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (!Flush()) return -1;  // an answer before a read (100 Continue) goes out first
    if (in_begin_ == in_end_) {
      const ssize_t n = Receive(in_.data(), in_.size());
      if (n <= 0) return n;
      in_begin_ = 0;
      in_end_ = static_cast<std::size_t>(n);
    }
    std::size_t n = std::min(size, in_end_ - in_begin_);
    if (tls_reading_headers) {
      if (header_bytes_ >= kHeaderCap) return -1;  // an endless header section
      n = std::min(n, kHeaderCap - header_bytes_);
      header_bytes_ += n;
    }
    std::memcpy(ptr, in_.data() + in_begin_, n);
    in_begin_ += n;
    return static_cast<ssize_t>(n);
  }

  // A new request begins: its request line and headers are counted against kHeaderCap.
  void StartRequest() {
    header_bytes_ = 0;
    tls_reading_headers = true;
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    if (size > kGather - std::min(kGather, out_.size())) {
      if (!Flush() || !SendAll(ptr, size)) return -1;
    } else {
      out_.append(ptr, size);
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = remote_ip_;
    port = remote_port_;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = local_ip_;
    port = local_port_;
  }
  socket_t socket() const override { return sock_; }

  // Sends what write() gathered; false when the connection cannot take it in time.
  bool Flush() const {
    if (out_.empty()) return true;
    const bool sent = SendAll(out_.data(), out_.size());
    out_.clear();
    return sent;
  }

  // The keep-alive wait: true when the next request's bytes are there, false after
  // `timeout_s`, or when the peer closed, or once `stopped()` (checked every 100 ms).
  template <typename Stopped>
  bool WaitForRequest(int timeout_s, Stopped&& stopped) const {
    if (in_begin_ < in_end_) return true;  // a pipelined request, read with the last one
    const std::int64_t end = NowNs() + timeout_s * 1'000'000'000LL;
    while (!stopped()) {
      const std::int64_t left_ms = (end - NowNs()) / 1'000'000;
      if (left_ms < 0) return false;
      if (Wait(POLLIN, std::min<std::int64_t>(left_ms, 100))) return true;
      if (failed_) return false;
    }
    return false;
  }

 private:
  static constexpr std::size_t kGather = 64 * 1024;

  // Waits for room to send: up to the write timeout, and never past the stop's deadline
  // (LimitWrites), which may come while it waits (checked every 100 ms).
  bool WaitForRoom() const {
    const std::int64_t end = NowNs() + limits_.write_timeout_s * 1'000'000'000LL;
    for (;;) {
      const std::int64_t until = std::min(end, write_deadline_ns_->load(std::memory_order_acquire));
      const std::int64_t left_ms = (until - NowNs()) / 1'000'000;
      if (left_ms <= 0) return false;
      if (Wait(POLLOUT, std::min<std::int64_t>(left_ms, 100))) return true;
      if (failed_) return false;
    }
  }

  // poll(2) for `events` up to `ms`; false on a timeout or an error (failed_ for an error or a
  // hang-up with nothing to read).
  bool Wait(short events, std::int64_t ms) const {
    pollfd entry{sock_, events, 0};
    for (;;) {
      const int n = ::poll(&entry, 1, static_cast<int>(std::min<std::int64_t>(ms, 1 << 30)));
      if (n > 0) {
        if ((entry.revents & events) != 0) return true;
        failed_ = true;  // POLLERR, POLLHUP without data, POLLNVAL
        return false;
      }
      if (n == 0) return false;
      if (errno != EINTR) {
        failed_ = true;
        return false;
      }
    }
  }

  // One recv of at most `size` bytes: what is there now, else after waiting up to the read
  // timeout. 0 at the end of the stream, -1 on an error or a timeout.
  ssize_t Receive(char* ptr, std::size_t size) const {
    for (;;) {
      const ssize_t n = ::recv(sock_, ptr, size, MSG_DONTWAIT);
      if (n >= 0) return n;
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
      if (!Wait(POLLIN, limits_.read_timeout_s * 1000LL)) return -1;
    }
  }

  // Sends all of [ptr, ptr + size), waiting for room as WaitForRoom allows.
  bool SendAll(const char* ptr, std::size_t size) const {
    while (size > 0) {
      const ssize_t n = ::send(sock_, ptr, size, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n > 0) {
        ptr += n;
        size -= static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && WaitForRoom()) {
        continue;
      }
      return false;
    }
    return true;
  }

  const socket_t sock_;
  const ConnectionLimits limits_;
  const std::atomic<std::int64_t>* const write_deadline_ns_;
  std::string remote_ip_, local_ip_;
  int remote_port_ = 0, local_port_ = 0;
  std::array<char, 4096> in_{};
  std::size_t in_begin_ = 0, in_end_ = 0;
  std::size_t header_bytes_ = 0;  // of the current request, while its headers are read
  mutable std::string out_;  // gathered writes (Flush is called from const reads)
  mutable bool failed_ = false;
};

}  // namespace

void CloseConnectionAfterAnswer() { tls_close_after_answer = true; }
bool ConnectionClosesAfterAnswer() { return tls_close_after_answer; }
void RequestHeadersRead() { tls_reading_headers = false; }

ConnectionServer::ConnectionServer(ConnectionLimits limits)
    : limits_(limits), write_deadline_ns_(kNoDeadline) {}

void ConnectionServer::LimitWrites(std::chrono::steady_clock::time_point deadline) {
  write_deadline_ns_.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count(),
      std::memory_order_release);
}

// What cpp-httplib's own loop does (process_server_socket: at most keep_alive_max requests,
// each after a keep-alive wait, until the listening socket is closed), with the connection's
// one stream, the answers flushed whole, and the close a handler asked for.
bool ConnectionServer::process_and_close_socket(socket_t sock) {
  Connection connection(sock, limits_, &write_deadline_ns_);
  const auto stopped = [this] { return svr_sock_ == INVALID_SOCKET; };
  bool ok = false;
  for (std::size_t left = std::max<std::size_t>(1, limits_.keep_alive_max); left > 0; --left) {
    if (stopped() || !connection.WaitForRequest(limits_.keep_alive_timeout_s, stopped)) break;
    tls_close_after_answer = false;
    connection.StartRequest();
    bool client_closes = false;
    ok = process_request(connection, left == 1, client_closes, nullptr);
    const bool sent = connection.Flush();
    if (!ok || !sent || client_closes || tls_close_after_answer) break;
  }
  tls_close_after_answer = false;
  tls_reading_headers = false;
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace bblib
