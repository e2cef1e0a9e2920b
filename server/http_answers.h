// The answers of the HTTP adapter (server/http_server.cc): the one error body and its sending,
// the security header maps, the content provider that closes a connection after its answer,
// and the worker pool that names its threads and counts the connections waiting for one.
// Internal to bblib_http (includes httplib.h: keep it out of files that use Eigen).
#pragma once

#include <httplib.h>
#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>

#include "core/status.h"
#include "server/connection_watch.h"

namespace bblib {

// The answer's body size: the body, or the Content-Length of one sent by a content provider.
std::size_t BytesOut(const httplib::Response& res);
void SendJson(httplib::Response& res, int status, const std::string& body);
void SendError(httplib::Response& res, int http_status, const std::string& code,
               const std::string& message, const std::map<std::string, std::string>& details);
// The error body for `status` (500s keep their detail in the log, never in the answer).
void SendStatus(httplib::Response& res, const Status& status);

// The security headers as a header map, made once: a new response's (empty) headers are
// assigned a copy of it, which clones the tree without the case-insensitive comparisons of
// five inserts (cpp-httplib's `ci` compares through tolower, a character at a time).
const httplib::Headers& SecurityHeaderMap(bool document);

// Sends `res`'s body through a content provider that writes all of it and then reports
// failure, which makes cpp-httplib 0.11.4 close the connection after the answer (it decides
// keep-alive from the request before routing; see PreRoute).
void CloseAfterAnswer(httplib::Response& res);

// cpp-httplib's thread pool with its workers named "bblib-http" (for `top -H`, perf and gdb):
// each job is wrapped so that a worker names itself once, when it runs its first connection.
// A job is one accepted connection (all its keep-alive requests), so the wrapper costs one
// allocation per connection, not per request. Thread-safety and failure as httplib::ThreadPool.
//
// It also counts the connections that wait for a worker (accepted, not yet served): while any
// does, each answer closes its connection (Impl::Configure's post-routing handler), so the
// worker moves on to a waiting connection instead of keeping an idle keep-alive client. Without
// that, as many keep-alive clients as workers (robots that post every second) held the whole
// pool, and a further client waited until one of them sent keep_alive_max requests.
class NamedThreadPool : public httplib::ThreadPool {
 public:
  NamedThreadPool(std::size_t threads, std::atomic<int>* waiting, ConnectionWatch* watch)
      : httplib::ThreadPool(threads), waiting_(waiting), watch_(watch) {}
  void enqueue(std::function<void()> fn) override {
    waiting_->fetch_add(1, std::memory_order_relaxed);
    httplib::ThreadPool::enqueue([fn = std::move(fn), waiting = waiting_, watch = watch_] {
      waiting->fetch_sub(1, std::memory_order_relaxed);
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
  std::atomic<int>* waiting_;  // owned by HttpServer::Impl, which outlives the pool
  ConnectionWatch* watch_;     // the same
};

}  // namespace bblib
