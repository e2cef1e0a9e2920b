// ConnectionServer: cpp-httplib's server with bblib's own connection loop. cpp-httplib 0.11.4
// parses each request and runs the handlers (Server::process_request); this class owns what
// happens around that on an accepted socket: the keep-alive wait, the socket reads and writes
// (its Stream), and the decision to close the connection after an answer.
//
// Why its own loop (docs/server.md, "The connection loop"):
// - Closing a connection after an answer. cpp-httplib decides to keep a connection from the
//   request's headers before any handler runs, so an answer that leaves a body unread on the
//   connection (a refusal before the body, cpp-httplib's own 400/414/416, a GET or HEAD that
//   declares a body) could not end it, and the body was then parsed as the next request past
//   the Host and token checks (request smuggling). Here a handler marks the connection
//   (CloseConnectionAfterAnswer) and the loop ends it after the answer, for every method.
// - Writes that cannot hold a stop: a client that does not read its answer blocks each send for
//   up to the write timeout, as often as the answer needs; after LimitWrites() no write waits
//   past its deadline, so a SIGTERM ends the server within its 2 s.
// - One stream per connection: bytes read past a request (a pipelined next request) are kept,
//   not dropped; the peer's and the local address are read once per connection, not per
//   request; an answer's headers and body go out in one send, with one wait at most, instead
//   of two sends with two polls and a peek each.
//
// Thread-safety: as httplib::Server. CloseConnectionAfterAnswer and ConnectionClosesAfterAnswer
// are for the worker thread serving the request (a thread-local mark), LimitWrites for any
// thread.
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace bblib {

// The worker's current connection ends after the answer being made (called from a handler,
// the pre- or post-routing handler or the error handler, on the worker thread).
void CloseConnectionAfterAnswer();
// Whether the current answer ends its connection (for its headers).
bool ConnectionClosesAfterAnswer();
// The worker's current request has its request line and headers read (PreRoute): from now on
// its reads are its body's, which the route's cap bounds. Before it, a request line and header
// section over kHeaderCap bytes fail the read (cpp-httplib's 400, and the connection ends):
// cpp-httplib bounds a header line but not how many there are, nor a request line's length
// before it has read all of it.
void RequestHeadersRead();
inline constexpr std::size_t kHeaderCap = 64 * 1024;

struct ConnectionLimits {
  std::size_t keep_alive_max = 100;  // requests per connection
  int keep_alive_timeout_s = 1;      // the wait for the next request
  int read_timeout_s = 5;            // per wait for bytes of a request
  int write_timeout_s = 5;           // per wait for room to send an answer
};

class ConnectionServer : public httplib::Server {
 public:
  explicit ConnectionServer(ConnectionLimits limits);

  // From now on no write waits past `deadline` (Stop: a client that does not read its answer
  // loses it instead of holding the stop).
  void LimitWrites(std::chrono::steady_clock::time_point deadline);

 private:
  bool process_and_close_socket(socket_t sock) override;

  const ConnectionLimits limits_;
  std::atomic<std::int64_t> write_deadline_ns_;  // steady clock; max: none
};

}  // namespace bblib
