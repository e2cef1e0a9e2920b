#include "server/http_router.h"

#include <set>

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

}  // namespace

HttpRouter::HttpRouter(std::size_t body_cap, std::size_t import_body_cap)
    : body_cap_(body_cap), import_body_cap_(import_body_cap) {
  const std::string cb = "/v1/casebases/{cb}";
  struct Def {
    RouteId id;
    const char* method;
    std::string pattern;
  };
  const Def defs[] = {
      {RouteId::kHealth, "GET", "/v1/health"},
      {RouteId::kMetrics, "GET", "/metrics"},
      {RouteId::kCaseBases, "GET", "/v1/casebases"},
      {RouteId::kCaseBases, "POST", "/v1/casebases"},
      {RouteId::kCaseBase, "GET", cb},
      {RouteId::kFeatures, "POST", cb + "/features"},
      {RouteId::kBehaviors, "GET", cb + "/behaviors"},
      {RouteId::kBehaviors, "POST", cb + "/behaviors"},
      {RouteId::kBehavior, "GET", cb + "/behaviors/{name}"},
      {RouteId::kConfigurations, "GET", cb + "/configurations"},
      {RouteId::kConfigurations, "POST", cb + "/configurations"},
      {RouteId::kConfiguration, "GET", cb + "/configurations/{name}"},
      {RouteId::kExperiences, "POST", cb + "/experiences"},
      {RouteId::kExperiences, "DELETE", cb + "/experiences"},
      {RouteId::kQuery, "POST", cb + "/query"},
      {RouteId::kEvaluations, "GET", cb + "/evaluations"},
      {RouteId::kStats, "GET", cb + "/stats"},
      {RouteId::kImport, "POST", cb + "/import"},
      {RouteId::kExport, "GET", cb + "/export"},
      {RouteId::kPlot, "GET", cb + "/plots/{name}"},
      {RouteId::kDashboard, "GET", "/"},
      {RouteId::kDashboardScript, "GET", "/dashboard.js"},
      {RouteId::kDashboardStyle, "GET", "/dashboard.css"},
  };
  for (const auto& def : defs) {
    routes_.push_back({def.id, def.method, def.pattern, Split(def.pattern)});
  }
}

std::vector<std::pair<std::string, std::string>> HttpRouter::Routes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& route : routes_) out.emplace_back(route.method, route.pattern);
  return out;
}

RouteMatch HttpRouter::Match(std::string_view method, std::string_view path) const {
  RouteMatch match;
  std::vector<std::string> parts = Split(path);
  std::set<std::string> methods;
  for (const auto& route : routes_) {
    if (route.segments.size() != parts.size()) continue;
    std::vector<std::string> params;
    bool same = true;
    for (std::size_t i = 0; i < parts.size() && same; ++i) {
      const auto& seg = route.segments[i];
      if (seg.size() > 2 && seg.front() == '{') {
        if (parts[i].empty()) same = false;
        params.push_back(parts[i]);
      } else {
        same = seg == parts[i];
      }
    }
    if (!same) continue;
    methods.insert(route.method);
    // HEAD is served like GET by cpp-httplib.
    if (route.method == method || (method == "HEAD" && route.method == "GET")) {
      match.kind = RouteMatch::Kind::kFound;
      match.route = route.id;
      match.pattern = route.pattern;
      match.params = std::move(params);
      match.writes = route.method == "POST" || route.method == "DELETE";
      // Queries are reads that carry a body.
      if (route.id == RouteId::kQuery) match.writes = false;
      match.public_asset = route.id == RouteId::kDashboard ||
                           route.id == RouteId::kDashboardScript ||
                           route.id == RouteId::kDashboardStyle;
      match.body_cap = route.id == RouteId::kImport ? import_body_cap_ : body_cap_;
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

}  // namespace bblib
