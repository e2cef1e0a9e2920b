// Prometheus metrics of the server: requests by route and status, request latency histograms
// by route, group-commit batch sizes, and gauges the caller sets (library counts). Rendered in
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

namespace bblib {

class Metrics {
 public:
  // Latency buckets (seconds) and batch-size buckets (operations).
  static constexpr std::array<double, 12> kLatencyBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 2.5};
  static constexpr std::array<double, 9> kBatchBuckets = {1, 2, 4, 8, 16, 32, 64, 128, 256};

  void ObserveRequest(const std::string& route, const std::string& method, int status,
                      double seconds);
  void ObserveBatch(std::size_t operations);
  // Sets a gauge such as bblib_library_evaluations{casebase="hexapod"}.
  void SetGauge(const std::string& name, const std::string& labels, double value);

  std::string Render() const;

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
  std::map<std::pair<std::string, std::string>, double> gauges_;
};

}  // namespace bblib
