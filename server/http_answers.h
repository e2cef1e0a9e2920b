// The answers of the HTTP adapter (server/http_server.cc): the one error body and its sending,
// the security header maps, and the worker pool that names its threads and counts the
// connections waiting for one.
// Internal to bblib_http (includes httplib.h: keep it out of files that use Eigen).
#pragma once

#include <httplib.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>

#include "core/status.h"
#include "server/connection_watch.h"

namespace bblib {

void SendJson(httplib::Response& res, int status, const std::string& body);
void SendError(httplib::Response& res, int http_status, const std::string& code,
               const std::string& message, const std::map<std::string, std::string>& details);
// The error body for `status` (500s keep their detail in the log, never in the answer).
void SendStatus(httplib::Response& res, const Status& status);

// The security headers as a header map, made once: a new response's (empty) headers are
// assigned a copy of it, which clones the tree without the case-insensitive comparisons of
// five inserts (cpp-httplib's `ci` compares through tolower, a character at a time).
const httplib::Headers& SecurityHeaderMap(bool document);

// The connections that wait for a worker, and the closes owed to them (NamedThreadPool counts,
// the post-routing handler decides). cpp-httplib serves one connection per worker, so as many
// keep-alive clients as workers (robots that post every second) would hold the whole pool, and
// a further client would wait until one of them sent keep_alive_max requests. While a
// connection waits, an answer may close its connection so that its worker moves on, but only
// one per waiting connection: `closing` counts the connections closed for a waiting one whose
// worker has not yet taken a waiting connection; an answer closes only while closing < waiting,
// so the other keep-alive clients keep their connections. An answer that closes anyway (the
// client asked, keep_alive_max, a refusal before the body) also counts as one.
// A close whose worker has not moved on after `stale` (its answer is a large body going to a
// slow reader: the worker is in that write for as long as the client keeps reading) no longer
// blocks the next one: a waiting connection then gets another close, so it waits at most about
// `stale` longer than with a prompt close, not for the whole slow transfer.
// Thread-safe (atomics; a pair read slightly apart errs towards fewer closes).
class PoolPressure {
 public:
  explicit PoolPressure(std::chrono::milliseconds stale = std::chrono::milliseconds(250))
      : stale_ns_(std::chrono::nanoseconds(stale).count()) {}
  void Enqueued() { waiting_.fetch_add(1, std::memory_order_relaxed); }
  // A waiting connection got a worker: it no longer waits, and a close owed to it is paid.
  void Started();
  int waiting() const { return waiting_.load(std::memory_order_relaxed); }
  // True, and one close counted, when a waiting connection has no close yet, or when the last
  // close is older than `stale` and a connection still waits: the caller's answer closes its
  // connection (or closes anyway).
  bool TakeClose();

 private:
  const std::int64_t stale_ns_;
  std::atomic<int> waiting_{0};  // accepted connections without a worker
  std::atomic<int> closing_{0};  // closes made for them, their workers not yet moved on
  std::atomic<std::int64_t> last_close_ns_{0};  // steady clock of the last close taken
};

// cpp-httplib's thread pool with its workers named "bblib-http" (for `top -H`, perf and gdb):
// each job is wrapped so that a worker names itself once, when it runs its first connection.
// A job is one accepted connection (all its keep-alive requests), so the wrapper costs one
// allocation per connection, not per request. It reports waiting connections to `pressure`
// (above) and the end of each connection to `watch`. Thread-safety and failure as
// httplib::ThreadPool.
class NamedThreadPool : public httplib::ThreadPool {
 public:
  NamedThreadPool(std::size_t threads, PoolPressure* pressure, ConnectionWatch* watch)
      : httplib::ThreadPool(threads), pressure_(pressure), watch_(watch) {}
  void enqueue(std::function<void()> fn) override {
    pressure_->Enqueued();
    httplib::ThreadPool::enqueue([fn = std::move(fn), pressure = pressure_, watch = watch_] {
      pressure->Started();
      thread_local bool named = false;
      if (!named) {
        (void)pthread_setname_np(pthread_self(), "bblib-http");
        named = true;
      }
      fn();
      watch->ConnectionEnded();  // the worker's slot names no connection until its next one
    });
  }

 private:
  PoolPressure* pressure_;  // owned by HttpServer::Impl, which outlives the pool
  ConnectionWatch* watch_;  // the same
};

}  // namespace bblib
