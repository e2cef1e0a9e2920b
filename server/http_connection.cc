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
#include <optional>
#include <string>
#include <string_view>

#include "server/header_check.h"
#include "server/plain_request.h"

namespace bblib {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::int64_t kNoDeadline = std::numeric_limits<std::int64_t>::max();

thread_local bool tls_close_after_answer = false;
thread_local std::shared_ptr<DeferredAnswer> tls_deferred;  // the current answer's, if deferred
thread_local bool tls_reading_headers = false;  // the current request's headers are not read yet
// The current request's HeaderSectionCheck (its connection's), for MalformedHeaderSection.
thread_local const HeaderSectionCheck* tls_header_check = nullptr;

std::atomic<long long> g_plain_read{0};
std::atomic<long long> g_sent_by_maker{0}, g_sent_by_worker{0}, g_left_to_worker{0}, g_failed{0};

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
    // Every wait for bytes is a recv that blocks for at most a slice (WaitForRequest, Receive).
    timeval slice{0, kSliceMs * 1000};
    (void)::setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &slice, sizeof(slice));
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
      header_check_.Feed(in_.data() + in_begin_, n);
    }
    std::memcpy(ptr, in_.data() + in_begin_, n);
    in_begin_ += n;
    return static_cast<ssize_t>(n);
  }

  // A new request begins: its request line and headers are counted against kHeaderCap and
  // checked for what cpp-httplib skips or misreads (HeaderSectionCheck).
  void StartRequest() {
    header_bytes_ = 0;
    tls_reading_headers = true;
    header_check_.Start();
    tls_header_check = &header_check_;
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

  // The plain request at the start of the buffer, if its request line and headers are all
  // there (ScanPlainRequest); its views point into the buffer until the next read.
  std::optional<PlainRequestView> ScanPlain() const {
    return ScanPlainRequest(std::string_view(in_.data() + in_begin_, in_end_ - in_begin_));
  }
  void Consume(std::size_t n) { in_begin_ += n; }

  // Drops what write() gathered (the placeholder written for a deferred answer).
  void DropGathered() { out_.clear(); }
  // Sends `bytes` now (after anything gathered); false when the connection cannot take them.
  bool Send(const std::string& bytes) const { return Flush() && SendAll(bytes.data(), bytes.size()); }

  // Sends what write() gathered; false when the connection cannot take it in time.
  bool Flush() const {
    if (out_.empty()) return true;
    const bool sent = SendAll(out_.data(), out_.size());
    out_.clear();
    return sent;
  }

  // What the keep-alive wait's `slice()` says between its slices.
  enum class Slice { kEnd, kGoOn, kAnswered };

  // The keep-alive wait: true when the next request's bytes are there, false after
  // `timeout_s`, or when the peer closed, or once `stopped()` or `slice()` says kEnd (both
  // checked every 100 ms). While `pending()` (an answer of the last request is not finished)
  // the timeout does not run out, and it starts again when `slice()` says kAnswered: the
  // client gets the whole keep-alive time after its answer, however long the commit took.
  // The wait is the read of the request's first bytes: a recv that blocks for at most a slice
  // (SO_RCVTIMEO), one system call per request instead of a poll and then a recv.
  template <typename Stopped, typename SliceFn, typename Pending>
  bool WaitForRequest(int timeout_s, Stopped&& stopped, SliceFn&& slice, Pending&& pending) {
    if (in_begin_ < in_end_) return true;  // a pipelined request, read with the last one
    if (!Flush()) return false;
    const std::int64_t timeout_ns = timeout_s * 1'000'000'000LL;
    std::int64_t end = NowNs() + timeout_ns;
    while (!stopped()) {
      const std::int64_t left_ms = (end - NowNs()) / 1'000'000;
      // While an answer is not sent, its keep-alive time has not begun: whole slices.
      if (!pending()) {
        if (left_ms < 0) return false;
        // The last part of the timeout: poll for it (a recv would wait a whole slice).
        if (left_ms < kSliceMs && !Wait(POLLIN, left_ms)) return false;
      }
      const ssize_t n = ::recv(sock_, in_.data(), in_.size(), 0);
      if (n > 0) {
        in_begin_ = 0;
        in_end_ = static_cast<std::size_t>(n);
        return true;
      }
      if (n == 0) return false;  // the peer closed (or the watch shut the socket down)
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        failed_ = true;
        return false;
      }
      switch (slice()) {
        case Slice::kEnd: return false;
        case Slice::kAnswered: end = NowNs() + timeout_ns; break;
        case Slice::kGoOn: break;
      }
    }
    return false;
  }

 private:
  static constexpr std::size_t kGather = 64 * 1024;
  static constexpr int kSliceMs = 100;  // the keep-alive wait checks for a stop this often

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
  // timeout. 0 at the end of the stream, -1 on an error or a timeout. The wait is the recv
  // itself, in slices (SO_RCVTIMEO): one system call when the bytes come within a slice (a
  // body sent after its headers), where MSG_DONTWAIT, poll and recv were three.
  ssize_t Receive(char* ptr, std::size_t size) const {
    const std::int64_t end = NowNs() + limits_.read_timeout_s * 1'000'000'000LL;
    for (;;) {
      const ssize_t n = ::recv(sock_, ptr, size, 0);
      if (n >= 0) return n;
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
      if (NowNs() >= end) return -1;  // the read timeout, to within a slice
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
  HeaderSectionCheck header_check_;  // of the current request, while its headers are read
  mutable std::string out_;  // gathered writes (Flush is called from const reads)
  mutable bool failed_ = false;
};

}  // namespace

void DeferredAnswer::Complete(Render render) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!armed_) {  // the worker is still in the request: it sends the answer (Arm)
    render_ = std::move(render);
    return;
  }
  const int sock = sock_;
  const bool close = close_;
  lock.unlock();
  std::string bytes;
  try {
    bytes = render(close);
  } catch (...) {  // out of memory: the connection ends without the answer
    Abandon();
    return;
  }
  std::size_t sent = 0;
  bool failed = false;
  while (sent < bytes.size()) {
    const ssize_t n =
        ::send(sock, bytes.data() + sent, bytes.size() - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      // A full socket (the client reads slowly): the worker sends the rest under its timeouts.
      failed = !(n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK));
      break;
    }
  }
  (failed ? g_failed : sent == bytes.size() ? g_sent_by_maker : g_left_to_worker)
      .fetch_add(1, std::memory_order_relaxed);
  lock.lock();
  if (!failed && sent < bytes.size()) remainder_.assign(bytes, sent);
  failed_ = failed;
  done_ = true;
  const bool wake = waiting_;
  lock.unlock();
  if (wake) finished_.notify_one();
}

void DeferredAnswer::Abandon() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (done_ || render_) return;  // complete: sent, or the worker will send it
  done_ = true;
  failed_ = true;
  const bool wake = waiting_;
  lock.unlock();
  if (wake) finished_.notify_one();
}

std::optional<std::string> DeferredAnswer::Arm(int sock, bool close) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (render_) {
    Render render = std::move(render_);
    render_ = nullptr;
    done_ = true;
    lock.unlock();
    try {
      std::string bytes = render(close);
      g_sent_by_worker.fetch_add(1, std::memory_order_relaxed);
      return bytes;
    } catch (...) {  // out of memory: Finish fails, the connection ends without the answer
      lock.lock();
      failed_ = true;
      return std::nullopt;
    }
  }
  sock_ = sock;
  close_ = close;
  armed_ = true;
  return std::nullopt;
}

bool DeferredAnswer::Done() {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

std::optional<std::string> DeferredAnswer::Finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  waiting_ = true;
  finished_.wait(lock, [this] { return done_; });
  waiting_ = false;
  if (failed_) return std::nullopt;
  return std::move(remainder_);
}

DeferredAnswerCounters DeferredAnswerStats() {
  return {g_sent_by_maker.load(), g_sent_by_worker.load(), g_left_to_worker.load(),
          g_failed.load()};
}

long long PlainRequestsRead() { return g_plain_read.load(); }

void DeferCurrentAnswer(std::shared_ptr<DeferredAnswer> answer) { tls_deferred = std::move(answer); }
bool CurrentAnswerDeferred() { return tls_deferred != nullptr; }

void CloseConnectionAfterAnswer() { tls_close_after_answer = true; }
bool ConnectionClosesAfterAnswer() { return tls_close_after_answer; }
void RequestHeadersRead() { tls_reading_headers = false; }
const char* MalformedHeaderSection() {
  return tls_header_check != nullptr ? tls_header_check->fault() : nullptr;
}

ConnectionServer::ConnectionServer(ConnectionLimits limits)
    : limits_(limits), write_deadline_ns_(kNoDeadline) {}

void ConnectionServer::LimitWrites(std::chrono::steady_clock::time_point deadline) {
  write_deadline_ns_.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count(),
      std::memory_order_release);
}

// What cpp-httplib's own loop does (process_server_socket: at most keep_alive_max requests,
// each after a keep-alive wait, until the listening socket is closed), with the connection's
// one stream, the answers flushed whole, the close a handler asked for, and deferred answers
// (DeferredAnswer): the worker waits for the next request while the answer is made, and
// finishes the answer (waits for it, sends what its maker left) before it reads on or closes.
bool ConnectionServer::process_and_close_socket(socket_t sock) {
  Connection connection(sock, limits_, &write_deadline_ns_);
  const auto stopped = [this] { return svr_sock_ == INVALID_SOCKET; };
  std::shared_ptr<DeferredAnswer> pending;  // a deferred answer not known to be sent
  const auto sent_deferred = [&] {
    if (!on_deferred_sent) return;
    std::string ip;
    int port = 0;
    connection.get_remote_ip_and_port(ip, port);
    on_deferred_sent(ip, port);
  };
  // False when the pending answer could not be delivered (the connection then ends).
  const auto finish = [&] {
    if (!pending) return true;
    std::optional<std::string> rest = pending->Finish();
    pending.reset();
    const bool sent = rest.has_value() && (rest->empty() || connection.Send(*rest));
    sent_deferred();
    return sent;
  };
  // Between the keep-alive wait's slices: a pending answer that its maker is done with is
  // finished now (what a full socket did not take is sent), not only when the next request
  // comes; the keep-alive time starts then.
  using Slice = Connection::Slice;
  const auto slice = [&] {
    if (!pending || !pending->Done()) return Slice::kGoOn;
    return finish() ? Slice::kAnswered : Slice::kEnd;
  };
  const auto has_pending = [&] { return pending != nullptr; };
  bool ok = false;
  for (std::size_t left = std::max<std::size_t>(1, limits_.keep_alive_max); left > 0; --left) {
    const bool next = !stopped() && connection.WaitForRequest(limits_.keep_alive_timeout_s,
                                                              stopped, slice, has_pending);
    if (!finish() || !next) break;
    tls_close_after_answer = false;
    tls_deferred.reset();
    connection.StartRequest();
    bool client_closes = false;
    std::optional<PlainRequestView> view;
    if (plain.answer) view = connection.ScanPlain();
    if (view && plain.takes(view->path)) {
      httplib::Request req;
      FillPlainRequest(*view, req);
      connection.Consume(view->head_size);  // the body is read through the stream
      connection.get_remote_ip_and_port(req.remote_addr, req.remote_port);
      connection.get_local_ip_and_port(req.local_addr, req.local_port);
      client_closes = view->close;
      g_plain_read.fetch_add(1, std::memory_order_relaxed);
      ok = plain.answer(req, view->content_length, connection, left == 1);
    } else {
      ok = process_request(connection, left == 1, client_closes, nullptr);
    }
    if (tls_deferred) {
      pending = std::move(tls_deferred);
      connection.DropGathered();  // cpp-httplib's placeholder answer
      const bool close = left == 1 || tls_close_after_answer || pending->request_says_close;
      if (std::optional<std::string> bytes = pending->Arm(sock, close)) {  // complete already
        const bool sent = connection.Send(*bytes);
        pending.reset();
        sent_deferred();
        if (!sent) break;
      }
      if (!ok || client_closes || close) break;  // finish() below: the close waits for it
      continue;
    }
    const bool sent = connection.Flush();
    if (!ok || !sent || client_closes || tls_close_after_answer) break;
  }
  (void)finish();
  tls_close_after_answer = false;
  tls_reading_headers = false;
  tls_header_check = nullptr;  // the connection's, gone with it
  tls_deferred.reset();
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace bblib
