#include "server/metrics.h"

#include <cstdio>

#include "core/canonical.h"

namespace bblib {

void Metrics::Observe(Histogram& h, const double* bounds, std::size_t n, double value) {
  if (h.buckets.empty()) h.buckets.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (value <= bounds[i]) {
      ++h.buckets[i];
      break;
    }
  }
  ++h.count;
  h.sum += value;
}

void Metrics::ObserveRequest(const std::string& route, const std::string& method, int status,
                             double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto at = routes_.find(route);
  if (at == routes_.end()) at = routes_.emplace(route, RouteStats{}).first;
  auto by_method = at->second.by_method.find(method);
  if (by_method == at->second.by_method.end()) {
    by_method = at->second.by_method.emplace(method, std::map<int, std::uint64_t>{}).first;
  }
  ++by_method->second[status];
  Observe(at->second.latency, kLatencyBuckets.data(), kLatencyBuckets.size(), seconds);
}

void Metrics::ObserveBatch(std::size_t operations, double commit_seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  Observe(batches_, kBatchBuckets.data(), kBatchBuckets.size(), static_cast<double>(operations));
  Observe(commits_, kLatencyBuckets.data(), kLatencyBuckets.size(), commit_seconds);
}

namespace {

// Escapes a label value (backslash, quote, newline) as the text format requires.
std::string Label(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') out.push_back('\\');
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out.push_back(c);
  }
  return out;
}

void RenderHistogram(std::string& out, const std::string& name, const std::string& labels,
                     const std::vector<std::uint64_t>& buckets, const double* bounds,
                     std::size_t n, std::uint64_t count, double sum) {
  std::uint64_t cumulative = 0;
  std::string sep = labels.empty() ? "" : labels + ",";
  for (std::size_t i = 0; i < n; ++i) {
    cumulative += i < buckets.size() ? buckets[i] : 0;
    out += name + "_bucket{" + sep + "le=\"" + FormatNumber(bounds[i]) + "\"} " +
           std::to_string(cumulative) + "\n";
  }
  out += name + "_bucket{" + sep + "le=\"+Inf\"} " + std::to_string(count) + "\n";
  std::string braces = labels.empty() ? "" : "{" + labels + "}";
  out += name + "_sum" + braces + " " + FormatNumber(sum) + "\n";
  out += name + "_count" + braces + " " + std::to_string(count) + "\n";
}

}  // namespace

std::string Metrics::Render() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out;
  out += "# HELP bblib_http_requests_total HTTP requests by route, method and status.\n";
  out += "# TYPE bblib_http_requests_total counter\n";
  // By route, then method, then status (the order of the former (route, method) keys).
  for (const auto& [route, stats] : routes_) {
    for (const auto& [method, statuses] : stats.by_method) {
      for (const auto& [status, count] : statuses) {
        out += "bblib_http_requests_total{route=\"" + Label(route) + "\",method=\"" +
               Label(method) + "\",status=\"" + std::to_string(status) + "\"} " +
               std::to_string(count) + "\n";
      }
    }
  }
  out += "# HELP bblib_http_request_duration_seconds Request latency by route.\n";
  out += "# TYPE bblib_http_request_duration_seconds histogram\n";
  for (const auto& [route, stats] : routes_) {
    const Histogram& h = stats.latency;
    RenderHistogram(out, "bblib_http_request_duration_seconds", "route=\"" + Label(route) + "\"",
                    h.buckets, kLatencyBuckets.data(), kLatencyBuckets.size(), h.count, h.sum);
  }
  out += "# HELP bblib_group_commit_batch_size Operations per committed write transaction.\n";
  out += "# TYPE bblib_group_commit_batch_size histogram\n";
  RenderHistogram(out, "bblib_group_commit_batch_size", "", batches_.buckets, kBatchBuckets.data(),
                  kBatchBuckets.size(), batches_.count, batches_.sum);
  out += "# HELP bblib_commit_duration_seconds Wall time of each committed write transaction "
         "beyond its operations: BEGIN, savepoints, COMMIT with its fsync (disk sync latency "
         "shows here).\n";
  out += "# TYPE bblib_commit_duration_seconds histogram\n";
  RenderHistogram(out, "bblib_commit_duration_seconds", "", commits_.buckets,
                  kLatencyBuckets.data(), kLatencyBuckets.size(), commits_.count, commits_.sum);
  if (!synchronous_.empty()) {
    out += "# HELP bblib_library_synchronous How the library's write connection makes a commit "
           "durable, as the engine reports it (SQLite PRAGMA synchronous, set by --sync; "
           "PostgreSQL synchronous_commit).\n# TYPE bblib_library_synchronous gauge\n";
    out += "bblib_library_synchronous{mode=\"" + Label(synchronous_) + "\"} 1\n";
  }
  return out;
}

void Metrics::SetSynchronous(const std::string& mode) {
  std::lock_guard<std::mutex> lock(mutex_);
  synchronous_ = mode;
}

std::string Metrics::RenderLibrary(const std::vector<std::pair<std::string, Counts>>* casebases) {
  std::string out =
      "# HELP bblib_library_up 1 when the library's counts below are current, 0 when its "
      "database could not be counted.\n# TYPE bblib_library_up gauge\n";
  out += casebases != nullptr ? "bblib_library_up 1\n" : "bblib_library_up 0\n";
  if (casebases == nullptr) return out;
  struct Kind {
    const char* name;
    const char* help;
    std::int64_t Counts::*count;
  };
  static constexpr Kind kKinds[] = {
      {"behaviors", "Behaviors (parameter sets and graphs)", &Counts::behaviors},
      {"configurations", "Configurations", &Counts::configurations},
      {"contexts", "Discretized contexts", &Counts::contexts},
      {"evaluations", "Evaluations (configuration, setup, context)", &Counts::evaluations},
      {"experiences", "Experiences recorded", &Counts::experiences},
      {"aggregates", "Imported aggregates", &Counts::aggregates},
      {"failures", "Failures summed over the evaluations", &Counts::failures},
  };
  for (const Kind& kind : kKinds) {
    const std::string name = std::string("bblib_library_") + kind.name;
    out += "# HELP " + name + " " + kind.help + ", by case base.\n# TYPE " + name + " gauge\n";
    for (const auto& [casebase, counts] : *casebases) {
      out += name + "{casebase=\"" + Label(casebase) + "\"} " +
             std::to_string(counts.*kind.count) + "\n";
    }
  }
  return out;
}

}  // namespace bblib
