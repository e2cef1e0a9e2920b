// Prometheus metrics of the server: requests by route and status, request latency histograms
// by route, group-commit batch sizes and commit durations, the library's synchronous mode; and
// the library's counts as gauges (RenderLibrary). Rendered in
// the Prometheus text exposition format (version 0.0.4). Thread-safe (one mutex; updates are
// a few map operations per request).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/counts.h"

namespace bblib {

class Metrics {
 public:
  // Latency buckets (seconds) and batch-size buckets (operations).
  static constexpr std::array<double, 12> kLatencyBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 2.5};
  static constexpr std::array<double, 9> kBatchBuckets = {1, 2, 4, 8, 16, 32, 64, 128, 256};

  void ObserveRequest(const std::string& route, const std::string& method, int status,
                      double seconds);
  // A committed write batch: its operations, and its commit time in seconds (the writer's time
  // beyond the operations' own: BEGIN, savepoints, COMMIT with its fsync; WriteQueue's
  // CommitHook).
  void ObserveBatch(std::size_t operations, double commit_seconds);
  std::string Render() const;
  // How the library's write connection makes a commit durable, as the engine reported it at
  // open (Service::synchronous_mode: SQLite's PRAGMA synchronous, "full" or "normal" from
  // --sync; PostgreSQL's synchronous_commit, "on" ...), rendered as
  // bblib_library_synchronous{mode="..."} 1 once set (RunServe sets it; empty: not rendered).
  void SetSynchronous(const std::string& mode);

  // The library's contents by case base as gauges, one per count of /v1/health
  // (bblib_library_experiences{casebase="hexapod"}, ...), and bblib_library_up: 1, or 0 and no
  // counts when the library could not be counted (`casebases` null: its database is
  // unavailable), so a scrape never shows stale counts. The /metrics route appends it to
  // Render()'s text, from Service::GetHealth (counted again only after a commit).
  static std::string RenderLibrary(const std::vector<std::pair<std::string, Counts>>* casebases);

 private:
  struct Histogram {
    std::vector<std::uint64_t> buckets;  // cumulative counts are computed when rendering
    std::uint64_t count = 0;
    double sum = 0;
  };
  static void Observe(Histogram& h, const double* bounds, std::size_t n, double value);

  // One route's requests by method and status, and its latency. Looked up by the caller's
  // strings (std::less<>): nothing is allocated for a route and method seen before.
  struct RouteStats {
    std::map<std::string, std::map<int, std::uint64_t>, std::less<>> by_method;
    Histogram latency;
  };

  mutable std::mutex mutex_;
  std::map<std::string, RouteStats, std::less<>> routes_;
  Histogram batches_;
  Histogram commits_;  // commit durations (kLatencyBuckets)
  std::string synchronous_;  // empty: not rendered
};

}  // namespace bblib
