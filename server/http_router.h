// The HTTP API's route table (SPEC section 5) and a matcher over path segments, independent of
// cpp-httplib so it can be tested and fuzzed alone. Knows which routes write (need the write
// token) and the body cap of each. Thread-safe (immutable after construction).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bblib {

enum class RouteId {
  kHealth,
  kMetrics,
  kCaseBases,
  kCaseBase,
  kFeatures,
  kBehaviors,
  kBehavior,
  kConfigurations,
  kConfiguration,
  kExperiences,
  kQuery,
  kEvaluations,
  kStats,
  kImport,
  kExport,
  kPlot,             // dashboard_routes.h
  kDashboard,
  kDashboardScript,
  kDashboardStyle,
};

struct RouteMatch {
  enum class Kind { kFound, kNoPath, kWrongMethod };
  Kind kind = Kind::kNoPath;
  RouteId route = RouteId::kHealth;
  std::string pattern;             // "/v1/casebases/{cb}/behaviors/{name}" (metrics label)
  std::vector<std::string> params;  // decoded path parameters, in pattern order
  std::string allowed;             // "GET, POST" (Allow header) for kWrongMethod
  bool writes = false;             // POST / DELETE: needs the write token
  bool public_asset = false;       // the dashboard's page, script and style: no token, no data
  std::size_t body_cap = 0;        // bytes
};

class HttpRouter {
 public:
  explicit HttpRouter(std::size_t body_cap, std::size_t import_body_cap);

  // `path` is the request path without the query string, percent-decoded by the caller.
  RouteMatch Match(std::string_view method, std::string_view path) const;
  // Match into `out`, reusing the storage of its strings and parameters: the server keeps one
  // RouteMatch per worker thread, so a request allocates nothing here once the thread's
  // strings have grown to the longest pattern (Match allocated the path's segments, the
  // pattern, the parameters and a set of methods per request: 1.3-1.6 us under perf).
  void MatchInto(std::string_view method, std::string_view path, RouteMatch* out) const;
  // Every (method, pattern) served, for the OpenAPI consistency test.
  std::vector<std::pair<std::string, std::string>> Routes() const;

 private:
  struct Route {
    RouteId id;
    std::string method;
    std::string pattern;
    std::vector<std::string> segments;  // "{x}" matches one non-empty segment
    std::vector<bool> is_param;         // per segment: "{x}"
    std::size_t method_index;           // in methods_
  };
  std::vector<Route> routes_;
  std::vector<std::string> methods_;  // the distinct methods of routes_, in byte order
  std::size_t max_segments_ = 0;
  std::size_t body_cap_;
  std::size_t import_body_cap_;
};

}  // namespace bblib
