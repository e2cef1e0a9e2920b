#include "server/http_router.h"

#include <algorithm>
#include <cstdint>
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
  std::set<std::string> methods;
  for (const auto& def : defs) methods.insert(def.method);
  methods_.assign(methods.begin(), methods.end());  // at most 32 (a bit each in MatchInto)
  for (const auto& def : defs) {
    Route route{def.id, def.method, def.pattern, Split(def.pattern), {}, 0};
    for (const auto& seg : route.segments) {
      route.is_param.push_back(seg.size() > 2 && seg.front() == '{');
    }
    route.method_index = static_cast<std::size_t>(
        std::find(methods_.begin(), methods_.end(), route.method) - methods_.begin());
    max_segments_ = std::max(max_segments_, route.segments.size());
    routes_.push_back(std::move(route));
  }
}

std::vector<std::pair<std::string, std::string>> HttpRouter::Routes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& route : routes_) out.emplace_back(route.method, route.pattern);
  return out;
}

RouteMatch HttpRouter::Match(std::string_view method, std::string_view path) const {
  RouteMatch match;
  MatchInto(method, path, &match);
  return match;
}

void HttpRouter::MatchInto(std::string_view method, std::string_view path,
                           RouteMatch* out) const {
  RouteMatch& match = *out;
  match.kind = RouteMatch::Kind::kNoPath;
  match.route = RouteId::kHealth;
  match.pattern.clear();
  match.params.clear();
  match.allowed.clear();
  match.writes = false;
  match.public_asset = false;
  match.body_cap = 0;
  // The path's segments as Split makes them, in place; a path with more segments than the
  // longest pattern matches nothing.
  constexpr std::size_t kMaxSegments = 16;
  std::string_view parts[kMaxSegments];
  std::size_t count = 0;
  {
    std::size_t start = !path.empty() && path.front() == '/' ? 1 : 0;
    while (start <= path.size()) {
      std::size_t slash = path.find('/', start);
      if (slash == std::string_view::npos) slash = path.size();
      if (count == max_segments_ || count == kMaxSegments) return;  // kNoPath
      parts[count++] = path.substr(start, slash - start);
      start = slash + 1;
    }
  }
  std::uint32_t methods = 0;  // bit i: methods_[i] serves this path
  for (const auto& route : routes_) {
    if (route.segments.size() != count) continue;
    bool same = true;
    for (std::size_t i = 0; i < count && same; ++i) {
      same = route.is_param[i] ? !parts[i].empty() : route.segments[i] == parts[i];
    }
    if (!same) continue;
    methods |= std::uint32_t{1} << route.method_index;
    // HEAD is served like GET by cpp-httplib.
    if (route.method == method || (method == "HEAD" && route.method == "GET")) {
      match.kind = RouteMatch::Kind::kFound;
      match.route = route.id;
      match.pattern.assign(route.pattern);
      std::size_t n = 0;
      for (std::size_t i = 0; i < count; ++i) n += route.is_param[i] ? 1 : 0;
      match.params.resize(n);
      for (std::size_t i = 0, k = 0; i < count; ++i) {
        if (route.is_param[i]) match.params[k++].assign(parts[i]);
      }
      match.writes = route.method == "POST" || route.method == "DELETE";
      // Queries are reads that carry a body.
      if (route.id == RouteId::kQuery) match.writes = false;
      match.public_asset = route.id == RouteId::kDashboard ||
                           route.id == RouteId::kDashboardScript ||
                           route.id == RouteId::kDashboardStyle;
      match.body_cap = route.id == RouteId::kImport ? import_body_cap_ : body_cap_;
      return;
    }
  }
  if (methods != 0) {
    match.kind = RouteMatch::Kind::kWrongMethod;
    for (std::size_t i = 0; i < methods_.size(); ++i) {
      if ((methods & (std::uint32_t{1} << i)) == 0) continue;
      if (!match.allowed.empty()) match.allowed += ", ";
      match.allowed += methods_[i];
    }
  }
}

}  // namespace bblib
