// ConnectionWatch: deadlines for the requests of the server's connections, so that slow clients
// cannot hold the worker pool.
//
// cpp-httplib 0.11.4 serves one connection per worker thread and bounds each recv by the read
// timeout (5 s), not a request: a client that sends a header line every 3 s (slowloris) holds a
// worker for as long as it likes, and as many such clients as workers lock everyone out (the
// audit of session 10 did it with 8). cpp-httplib gives no access to a connection's socket, so
// the watch finds the accepted sockets in /proc/self/fd (local port = the server's, with a peer)
// and matches them by peer address to what the workers report:
// - RequestStarted (the headers are read: PreRoute), Handling (the body is read: the handler
//   runs), Answered (the answer is written: the logger). A request's headers and body must
//   arrive within `request_timeout` of the connection's previous answer, plus 1 s per MiB of the
//   declared body (an import of 256 MiB gets 256 s more); while a handler runs there is no
//   deadline (that time is the server's). The idle wait of a keep-alive connection for its next
//   request does not count: cpp-httplib ends that wait itself after its keep-alive timeout
//   (`idle_allowance`), so the next request gets `request_timeout` from the latest moment it
//   could start. Otherwise a keep-alive timeout at least as long as the request timeout would
//   have idle connections cut by the watch, not ended by cpp-httplib.
// - A connection no worker has reported yet (its first request's headers are not complete) gets
//   `request_timeout` from when the watch first saw it, but only while nothing waits unread in
//   its receive queue: a connection queued for a busy pool has its request there and is left
//   alone.
// - Past the deadline the socket is shut down (both ways): the worker's recv ends and cpp-httplib
//   closes the connection. The client sees the connection end without an answer; nothing it
//   sent was acted on.
// The scan runs every 250 ms on its own thread ("bblib-watch"); the workers' reports are a few
// atomic stores into their own slot (the peer text is compared, and copied only when a worker
// starts on another connection).
//
// Also CloseForStop(), for Stop(): no handler starts after it (Handling() answers false), and the
// receiving side of every accepted connection whose worker is not in a handler is shut down, so
// workers waiting for bytes (an idle keep-alive connection, a request cut off after its headers)
// end at once, while a request being handled keeps its connection and gets its whole answer.
// (cpp-httplib's own stream wrote nothing to a socket whose receiving side was shut down; the
// server's stream, server/http_connection.h, still sends its answer, and the rule stays.)
// A handler's check and Stop's look at that worker's phase take the worker's slot lock, so a
// request is either handled and answered, or refused before anything of it was done.
//
// Thread-safety: the reports come from any worker thread (each into its own slot); Start/Stop
// from the owner. Linux only (/proc/self/fd).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace bblib {

class ConnectionWatch {
 public:
  // `idle_allowance`: the server's keep-alive timeout (see above).
  explicit ConnectionWatch(std::chrono::milliseconds request_timeout,
                           std::chrono::milliseconds idle_allowance = {})
      : timeout_(request_timeout), idle_(idle_allowance) {}
  ~ConnectionWatch() { Stop(); }
  ConnectionWatch(const ConnectionWatch&) = delete;
  ConnectionWatch& operator=(const ConnectionWatch&) = delete;

  void Start(int port);  // the thread; port: the server's, once bound
  void Stop();           // idempotent

  // Reports of the worker thread serving the connection from `addr`:`port` (the request's
  // remote_addr and remote_port).
  void RequestStarted(const std::string& addr, int port, std::size_t body_length);
  // The handler is about to run: false once CloseForStop began (the caller answers 503 and
  // does nothing of the request; its connection's reads may be shut down already).
  [[nodiscard]] bool Handling();
  void Answered(const std::string& addr, int port);
  // The worker is done with its connection (NamedThreadPool, after each job): its slot names
  // none, so a later connection from the same address and port is not judged by it.
  void ConnectionEnded();

  std::uint64_t cut() const { return cut_.load(); }  // connections shut down for being slow

  // Stop(): from now on Handling() answers false (idempotent).
  void CloseHandlers() { handlers_closed_.store(true, std::memory_order_seq_cst); }
  // Stop(): CloseHandlers, then shuts down the receiving side of every connection accepted on
  // `port` whose worker is not in a handler (see above).
  void CloseForStop(int port);

 private:
  enum Phase : int { kWaiting = 0, kBody = 1, kHandling = 2 };
  struct Slot {  // one per worker thread, never freed while the watch lives
    std::mutex mutex;  // guards peer and deadline_ns, set together
    std::string peer;  // "addr:port" of the connection the worker serves; empty: none
    std::int64_t deadline_ns = 0;  // steady clock
    std::atomic<int> phase{kWaiting};
  };
  Slot* Own();  // the calling worker's slot
  void Set(const std::string& addr, int port, Phase phase, std::chrono::nanoseconds allowance);
  void Run();
  void Scan();

  const std::chrono::milliseconds timeout_;
  const std::chrono::milliseconds idle_;  // a kept-alive connection's wait for its next request
  int port_ = 0;
  std::mutex mutex_;  // guards slots_, stopping_
  std::deque<Slot> slots_;
  bool stopping_ = false;
  std::condition_variable wake_;
  std::map<std::string, std::chrono::steady_clock::time_point> first_seen_;  // the thread's
  std::atomic<std::uint64_t> cut_{0};
  std::atomic<bool> handlers_closed_{false};  // CloseForStop began (seq_cst: see Handling)
  std::thread thread_;
};

}  // namespace bblib
