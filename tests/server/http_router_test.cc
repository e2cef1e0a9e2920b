// HttpRouter::MatchInto (no allocation per request once a thread's RouteMatch has grown) against
// the former matcher, kept here verbatim as the reference (it split the path into strings and
// collected the methods in a std::set): the same kind, route, pattern, parameters, Allow list,
// write flag, public flag and cap for fixed and random paths and methods, and a RouteMatch
// reused across matches carries nothing over from the one before.
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "server/http_router.h"

namespace bblib {
namespace {

std::vector<std::string> Split(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  if (!path.empty() && path.front() == '/') start = 1;
  while (start <= path.size()) {
    std::size_t slash = path.find('/', start);
    if (slash == std::string_view::npos) slash = path.size();
    parts.emplace_back(path.substr(start, slash - start));
    start = slash + 1;
  }
  return parts;
}

// The former HttpRouter::Match over the router's own table (Routes()), caps as given.
RouteMatch ReferenceMatch(const HttpRouter& router, std::size_t body_cap,
                          std::size_t import_body_cap, std::string_view method,
                          std::string_view path) {
  RouteMatch match;
  std::vector<std::string> parts = Split(path);
  std::set<std::string> methods;
  for (const auto& [route_method, pattern] : router.Routes()) {
    std::vector<std::string> segments = Split(pattern);
    if (segments.size() != parts.size()) continue;
    std::vector<std::string> params;
    bool same = true;
    for (std::size_t i = 0; i < parts.size() && same; ++i) {
      const auto& seg = segments[i];
      if (seg.size() > 2 && seg.front() == '{') {
        if (parts[i].empty()) same = false;
        params.push_back(parts[i]);
      } else {
        same = seg == parts[i];
      }
    }
    if (!same) continue;
    methods.insert(route_method);
    if (route_method == method || (method == "HEAD" && route_method == "GET")) {
      // The route's id: the router's for the pattern's own text ("{cb}" is a segment).
      RouteMatch own = router.Match(route_method, pattern);
      match.kind = RouteMatch::Kind::kFound;
      match.route = own.route;
      match.pattern = pattern;
      match.params = std::move(params);
      match.writes = route_method == "POST" || route_method == "DELETE";
      if (own.route == RouteId::kQuery) match.writes = false;
      match.public_asset = own.route == RouteId::kDashboard ||
                           own.route == RouteId::kDashboardScript ||
                           own.route == RouteId::kDashboardStyle;
      match.body_cap = own.route == RouteId::kImport ? import_body_cap : body_cap;
      return match;
    }
  }
  if (!methods.empty()) {
    match.kind = RouteMatch::Kind::kWrongMethod;
    for (const auto& m : methods) {
      if (!match.allowed.empty()) match.allowed += ", ";
      match.allowed += m;
    }
  }
  return match;
}

void ExpectSame(const RouteMatch& got, const RouteMatch& want, const std::string& what) {
  EXPECT_EQ(got.kind, want.kind) << what;
  EXPECT_EQ(got.route, want.route) << what;
  EXPECT_EQ(got.pattern, want.pattern) << what;
  EXPECT_EQ(got.params, want.params) << what;
  EXPECT_EQ(got.allowed, want.allowed) << what;
  EXPECT_EQ(got.writes, want.writes) << what;
  EXPECT_EQ(got.public_asset, want.public_asset) << what;
  EXPECT_EQ(got.body_cap, want.body_cap) << what;
}

TEST(HttpRouterMatchIntoTest, EqualsTheFormerMatcherOnFixedAndRandomPaths) {
  const HttpRouter router(100, 1000);
  const std::vector<std::string> methods = {"GET", "POST", "DELETE", "HEAD", "PUT", "OPTIONS",
                                            "", "get"};
  std::vector<std::string> paths = {
      "", "/", "//", "/v1", "/v1/", "/v1/health", "/v1/health/", "/metrics", "/dashboard.js",
      "/dashboard.css", "/v1/casebases", "/v1/casebases/", "/v1/casebases/hexapod",
      "/v1/casebases/hexapod/", "/v1/casebases//behaviors", "/v1/casebases/h/behaviors",
      "/v1/casebases/h/behaviors/", "/v1/casebases/h/behaviors/planar~1a2b", "/v1/casebases/h/experiences",
      "/v1/casebases/h/query", "/v1/casebases/h/import", "/v1/casebases/h/export",
      "/v1/casebases/h/plots/p", "/v1/casebases/h/plots/", "/v1/casebases/h/stats",
      "/v1/casebases/h/evaluations", "/v1/casebases/h/configurations/c",
      "/v1/casebases/h/features", "v1/health", "/v1/casebases/a/b/c/d/e/f/g/h/i/j/k/l/m/n/o/p/q",
      "/v1/casebases/a/behaviors/b/c", "/v1/casebases/{cb}/query", "/v1/casebases/%2F/query"};
  // Random paths over the routes' own segments, empty ones and others, up to 20 segments.
  const std::vector<std::string> words = {"v1", "casebases", "hexapod", "behaviors",
                                          "configurations", "experiences", "query", "plots",
                                          "", "x", "health", "metrics", "import", "export",
                                          "stats", "evaluations", "features", "{cb}"};
  std::mt19937_64 rng(4);
  for (int i = 0; i < 20000; ++i) {
    std::string path = rng() % 8 == 0 ? "" : "/";
    const int n = static_cast<int>(rng() % (rng() % 4 == 0 ? 21 : 6));
    for (int k = 0; k < n; ++k) {
      if (k > 0) path += "/";
      path += words[rng() % words.size()];
    }
    paths.push_back(path);
  }
  RouteMatch reused;  // as the server's worker threads keep theirs
  for (const auto& path : paths) {
    for (const auto& method : methods) {
      RouteMatch want = ReferenceMatch(router, 100, 1000, method, path);
      const std::string what = method + " " + path;
      ExpectSame(router.Match(method, path), want, what);
      router.MatchInto(method, path, &reused);
      ExpectSame(reused, want, what + " (reused)");
      if (::testing::Test::HasFailure()) return;
    }
  }
}

}  // namespace
}  // namespace bblib
