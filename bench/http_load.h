// A small HTTP load generator and the baselines of bench/http_bench.cc: `connections` threads,
// each with its own keep-alive connection (a cpp-httplib Client or a plain socket, TCP_NODELAY),
// post bodies (or send GETs) for a bounded time and request count and record every request's
// latency; a bare cpp-httplib echo server with the bblib server's settings; and the file
// system's measured fsync time.
// Thread-safety: RunLoad blocks until its threads finish; EchoServer serves on its own thread
// and stops in its destructor. Failures are counted (and the first one described), not thrown.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace bblib::bench {

struct LoadSpec {
  int port = 0;
  std::string path;
  int connections = 1;
  std::chrono::milliseconds duration{1000};
  std::uint64_t max_requests_per_connection = 1'000'000;
  // The body of request `seq` on connection `connection` (called on that connection's thread),
  // POSTed as application/json; empty: GET requests.
  std::function<std::string(int connection, std::uint64_t seq)> body;
  // kHttplib: a cpp-httplib Client per connection (two send()s per request, a poll and a
  // liveness probe before each, headers parsed into a map). kRaw: a plain socket per
  // connection that sends each request in one send() and reads the status line,
  // Content-Length and Connection headers and the body, as wrk does: less client CPU on the
  // cores the server shares. Both are the same for every server they load.
  enum class Client { kHttplib, kRaw } client = Client::kHttplib;
};

struct LoadResult {
  std::uint64_t requests = 0;  // answered with a 2xx status
  std::uint64_t errors = 0;    // transport failures and non-2xx answers
  std::string first_error;     // a transport error says which request of its connection failed
  double seconds = 0;          // wall time from the first request to the last answer
  double requests_per_second = 0;
  double p50_ms = 0;
  double p99_ms = 0;
};

LoadResult RunLoad(const LoadSpec& spec);

// Prints one line: `name` padded to `width`, requests/s, p50 and p99, the counts, then the first
// error when there was one.
void PrintLoadRow(const char* name, const LoadResult& r, int width = 26);

// POST /echo answers the body as application/json; the thread pool, TCP_NODELAY, keep-alive,
// timeouts and listen backlog are those of server/http_server.cc's Configure() and Bind().
class EchoServer {
 public:
  static constexpr int kListenBacklog = 1024;  // server/http_server.cc's kListenBacklog
  EchoServer(std::size_t threads, int keep_alive_max, int keep_alive_timeout_s);
  ~EchoServer();
  int port() const { return port_; }

 private:
  httplib::Server server_;
  std::thread thread_;
  int port_ = 0;
};

// The median time (ms) of `count` 4 KiB writes each followed by fsync (and by fdatasync) on a
// file in `dir`: the floor of one durable commit there.
struct FsyncTime {
  double fsync_ms = 0;
  double fdatasync_ms = 0;
};
FsyncTime MeasureFsync(const std::string& dir, int count);

// The value at quantile q (0..1) of `samples` (nearest rank; sorts the vector).
double Quantile(std::vector<double>& samples, double q);

}  // namespace bblib::bench
