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
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace bblib {

// An answer made after its handler returned, on another thread: the ingest route's, from the
// writer's answer thread once the commit is done (docs/server.md, "Answers from the answer
// thread"). The handler defers the current answer (DeferCurrentAnswer); what cpp-httplib then
// writes for it is dropped, and the answer's bytes come from the renderer given to Complete.
// The worker's loop arms it with the connection after the request (Arm); whichever of the two
// comes second renders the answer and sends it:
// - the maker's thread sends without waiting (MSG_DONTWAIT); what does not fit into the socket
//   is left to the worker, which sends it with its write timeouts (and the stop's deadline);
// - the worker sends it as any answer.
// The worker neither handles a next request nor closes the connection before the answer is
// sent (Finish), so answers keep their order and the socket outlives every send. Meanwhile the
// worker waits for the client's next request, its one sleep per request: the request thread
// no longer sleeps until the commit and is woken for it.
//
// Thread-safe: Complete from any thread, once; Arm, Finish and Done from the worker.
class DeferredAnswer {
 public:
  using Render = std::function<std::string(bool close)>;  // the answer's bytes, whole

  // The answer is ready: `render(close)` makes its bytes, `close` saying whether the
  // connection ends after it (its Connection or Keep-Alive header).
  void Complete(Render render);

  // The request's own "Connection: close" (the handler sets it: the answer's header says so).
  bool request_says_close = false;

  // The maker gives up (its owner is gone without Complete, or rendering failed): the worker
  // ends the connection without this answer. Nothing once the answer is complete.
  void Abandon();

  // The worker, after the request: the connection's socket and whether the answer's header
  // closes the connection. The bytes to send now when the answer is complete already, else
  // nothing (the maker's thread will send it, or it was abandoned: Finish says so).
  std::optional<std::string> Arm(int sock, bool close);
  // Whether the maker's thread is done with the answer (Finish will not wait).
  bool Done();
  // The worker: waits until the maker's thread is done with the answer; what it left to send
  // (empty when all of it was sent), or nothing when its send failed.
  std::optional<std::string> Finish();

 private:
  std::mutex mutex_;
  std::condition_variable finished_;
  Render render_;  // set by Complete before Arm
  int sock_ = -1;
  bool close_ = false;
  bool armed_ = false;
  bool done_ = false;     // the maker's thread is done (sent, left remainder_, or failed)
  bool failed_ = false;   // its send failed
  bool waiting_ = false;  // the worker waits in Finish
  std::string remainder_;
};

// Process-wide counts of deferred answers (tests, benchmarks): sent by their maker's thread,
// sent by the worker (complete before the worker armed them), those whose maker's thread met a
// full socket and left the rest to the worker, and those whose maker's send failed.
struct DeferredAnswerCounters {
  long long sent_by_maker = 0;
  long long sent_by_worker = 0;
  long long left_to_worker = 0;
  long long failed = 0;
};
DeferredAnswerCounters DeferredAnswerStats();
// Process-wide count of the requests ConnectionServer read itself (PlainRequests), for tests.
long long PlainRequestsRead();

// From a handler: the current answer is `answer`'s, made later (see DeferredAnswer).
void DeferCurrentAnswer(std::shared_ptr<DeferredAnswer> answer);
// Whether the worker's current answer is deferred (the logger skips it: it is logged when made).
bool CurrentAnswerDeferred();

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
// What is wrong with the current request's header section, as the connection read it for
// cpp-httplib (HeaderSectionCheck, server/header_check.h), or nullptr. PreRoute refuses such a
// request with 400 and ends its connection. (Plain requests have none: ScanPlainRequest takes
// only well-formed lines.)
const char* MalformedHeaderSection();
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

  // Runs on the worker when a deferred answer of its connection was sent (before the worker
  // reads on): the peer's address and port. Set before the server starts.
  std::function<void(const std::string& ip, int port)> on_deferred_sent;

  // Requests the loop reads itself (server/plain_request.h): a request whose request line and
  // headers are in the connection's buffer, that ScanPlainRequest takes and whose path `takes`,
  // is given to `answer` instead of to cpp-httplib's process_request: the request without its
  // body, the body's length (the stream reads it, as cpp-httplib would: its first bytes from
  // the buffer), the stream, and whether the connection ends after this request
  // (keep_alive_max). `answer` writes the answer to the stream; false when the write failed.
  // Both set before the server starts, or neither (cpp-httplib reads every request).
  struct PlainRequests {
    std::function<bool(std::string_view path)> takes;
    std::function<bool(httplib::Request& req, std::size_t body_length, httplib::Stream& strm,
                       bool close_connection)>
        answer;
  };
  PlainRequests plain;

 private:
  bool process_and_close_socket(socket_t sock) override;

  const ConnectionLimits limits_;
  std::atomic<std::int64_t> write_deadline_ns_;  // steady clock; max: none
};

}  // namespace bblib
