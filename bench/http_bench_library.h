// The bblib side of bench/http_bench.cc: an in-process server (Service + HttpServer on an
// OS-chosen 127.0.0.1 port over a library file), the bodies it is sent, and the 10k-evaluation
// library the query runs use. Owns its service, server and serving thread; not thread-safe
// itself (the server it runs is). Failures are reported by ok() / false returns.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "server/http_server.h"
#include "server/metrics.h"
#include "server/service.h"

namespace bblib::bench {

class BenchServer {
 public:
  // `read_plain_requests`: HttpOptions::read_plain_requests.
  BenchServer(const std::string& db, SyncMode sync, std::size_t max_batch, std::size_t threads,
              bool read_plain_requests = true);
  ~BenchServer();
  bool ok() const { return port_ > 0; }
  int port() const { return port_; }
  Service& service() { return *service_; }
  // Evaluations of case base hexapod, and operations per committed transaction so far.
  std::int64_t Evaluations();
  double MeanBatch() const;
  void Stop();

 private:
  Metrics metrics_;
  std::unique_ptr<Service> service_;
  std::unique_ptr<HttpServer> http_;
  std::thread thread_;
  int port_ = 0;
};

// Adds behavior "pattern" and configuration "walk" (what ExperienceBody names).
bool AddWalkConfiguration(BenchServer& server);

// A complete hexapod experience for configuration "walk"; the context depends on `connection`
// (a few evaluations share the load), the values on `seq`.
std::string ExperienceBody(const std::string& id, int connection, std::uint64_t seq);

// `configurations` configurations with one experience in each of `contexts` distinct contexts:
// configurations * contexts evaluations, recorded through the Service in batches.
bool BuildQueryLibrary(BenchServer& server, int configurations, int contexts);

// SPEC section 5's query body.
std::string QueryBody();

}  // namespace bblib::bench
