#include "server/dashboard_routes.h"

#include <charconv>
#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>

#include "core/maturity_summary.h"
#include "protocol/maturity_json.h"
#include "report/plots.h"
#include "server/dashboard_assets.h"
#include "server/service.h"

namespace bblib {
namespace {

RouteReply Reply(std::string body, std::string content_type) {
  RouteReply reply;
  reply.body = std::move(body);
  reply.content_type = std::move(content_type);
  return reply;
}

RouteReply Error(Status status) {
  RouteReply reply;
  reply.status = std::move(status);
  return reply;
}

Result<std::int64_t> IntParam(const ParamGetter& param, const std::string& key,
                              std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
  auto text = param(key);
  if (!text) return fallback;
  std::int64_t value = 0;
  auto [ptr, error] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (error != std::errc() || ptr != text->data() + text->size() || value < lo || value > hi) {
    return InvalidArgument("query parameter " + key + " must be an integer in [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "]",
                           key);
  }
  return value;
}

// Reports shared by the requests of one dashboard refresh (the stats and eight plots): keyed by
// library, case base, filters, options, the case base's counts and its schema's size, kept for
// kReportTtl after it was built. A write that adds contributions changes the counts and so misses
// at once; one that leaves every count as it was (a forget and an equal-sized import) shows after
// the TTL at the latest. Concurrent requests for one key wait for one build. Thread-safe.
class ReportCache {
 public:
  using Shared = std::shared_ptr<const Result<StatsReport>>;
  static constexpr auto kReportTtl = std::chrono::seconds(2);

  Shared Get(const std::string& key, const std::function<Result<StatsReport>()>& build) {
    std::shared_future<Shared> future;
    std::promise<Shared> promise;
    bool builder = false;
    auto now = std::chrono::steady_clock::now();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = entries_.begin(); it != entries_.end();) {
        it = now - it->second.at > kReportTtl ? entries_.erase(it) : std::next(it);
      }
      auto it = entries_.find(key);
      if (it != entries_.end()) {
        future = it->second.report;
      } else {
        builder = true;
        future = promise.get_future().share();
        if (entries_.size() < 16) entries_[key] = Entry{now, future};
      }
    }
    if (builder) {
      promise.set_value(std::make_shared<const Result<StatsReport>>(build()));
      // The TTL counts from the end of the build.
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = entries_.find(key); it != entries_.end()) {
        it->second.at = std::chrono::steady_clock::now();
      }
    }
    return future.get();
  }

 private:
  struct Entry {
    std::chrono::steady_clock::time_point at;
    std::shared_future<Shared> report;
  };
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

ReportCache& Cache() {
  static ReportCache cache;
  return cache;
}

// The report of a case base under the request's filters (setup, source) and options.
Result<ReportCache::Shared> BuildReport(Service& service, const std::string& casebase,
                                        const ParamGetter& param) {
  BBLIB_ASSIGN_OR_RETURN(Schema schema, service.GetCaseBase(casebase));
  SummaryOptions options;
  BBLIB_ASSIGN_OR_RETURN(options.min_n, IntParam(param, "min_n", 5, 1, 1'000'000'000));
  BBLIB_ASSIGN_OR_RETURN(std::int64_t top, IntParam(param, "top", 10, 0, 1000));
  options.top_contexts = static_cast<std::size_t>(top);
  MaturityFilter filter{param("setup").value_or(""), param("source").value_or("")};
  BBLIB_ASSIGN_OR_RETURN(Counts counts, service.Count(casebase));
  std::string key =
      service.uuid() + '\n' + casebase + '\n' + filter.setup + '\n' + filter.source + '\n';
  for (std::int64_t v : {options.min_n, top, counts.behaviors, counts.configurations,
                         counts.contexts, counts.evaluations, counts.experiences, counts.aggregates,
                         counts.failures, static_cast<std::int64_t>(schema.state.size()),
                         static_cast<std::int64_t>(schema.performance.size())}) {
    key += std::to_string(v) + ',';
  }
  return Cache().Get(key, [&]() -> Result<StatsReport> {
    EvaluationFilter evaluation_filter;
    evaluation_filter.setup = filter.setup;
    BBLIB_ASSIGN_OR_RETURN(auto evaluations, service.ListEvaluations(casebase, evaluation_filter));
    BBLIB_ASSIGN_OR_RETURN(LibraryContent content, service.Export(casebase));
    if (content.casebases.empty()) return NotFound("no case base '" + casebase + "'");
    return BuildStatsReport(schema, counts, &content.casebases[0], std::move(evaluations), filter,
                            options);
  });
}

constexpr const char* kSvg = "image/svg+xml";

}  // namespace

RouteReply StatsRoute(Service& service, const std::string& casebase, const ParamGetter& param) {
  auto shared = BuildReport(service, casebase, param);
  if (!shared.ok()) return Error(shared.status());
  const Result<StatsReport>& report = **shared;
  if (!report.ok()) return Error(report.status());
  return Reply(EncodeStatsReportJson(*report), "application/json");
}

RouteReply PlotRoute(Service& service, const std::string& casebase, const std::string& name,
                     const ParamGetter& param) {
  auto shared = BuildReport(service, casebase, param);
  if (!shared.ok()) return Error(shared.status());
  const Result<StatsReport>& report = **shared;
  if (!report.ok()) return Error(report.status());
  const Schema& schema = report->schema;
  if (name == "growth.svg") return Reply(report::GrowthSvg(report->growth, schema.name), kSvg);
  if (name == "boxplot-action.svg" || name == "boxplot-meta.svg") {
    auto kind = name == "boxplot-action.svg" ? PerformanceKind::kAction : PerformanceKind::kMeta;
    return Reply(report::BoxPlotsSvg(schema, report->maturity.boxplots, kind), kSvg);
  }
  if (name == "coverage.svg") {
    if (schema.state.empty()) return Error(NotFound("the case base has no state features"));
    int x = 0, y = schema.state.size() > 1 ? 1 : 0;
    for (auto [key, index] : {std::pair<const char*, int*>{"x", &x}, {"y", &y}}) {
      if (auto feature = param(key)) {
        *index = schema.FindState(*feature);
        if (*index < 0) {
          return Error(Unprocessable("no state feature '" + *feature + "' in " + schema.name, key));
        }
      }
    }
    return Reply(
        report::CoverageHeatmapSvg(schema, report->evaluations, static_cast<std::size_t>(x),
                                   static_cast<std::size_t>(y)),
        kSvg);
  }
  const std::string prefix = "histogram-", suffix = ".svg";
  if (name.size() > prefix.size() + suffix.size() && name.rfind(prefix, 0) == 0 &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    std::string feature = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    int index = schema.FindState(feature);
    if (index >= 0) {
      return Reply(report::HistogramSvg(
                       report->maturity.histograms[static_cast<std::size_t>(index)], schema.name),
                   kSvg);
    }
  }
  return Error(NotFound("no plot '" + name +
                        "': plots are growth.svg, boxplot-action.svg, boxplot-meta.svg, "
                        "coverage.svg and histogram-<state feature>.svg"));
}

RouteReply DashboardAssetRoute(RouteId route) {
  namespace a = dashboard_assets;
  auto text = [](const unsigned char* bytes, std::size_t size) {
    return std::string(reinterpret_cast<const char*>(bytes), size);
  };
  switch (route) {
    case RouteId::kDashboardScript:
      return Reply(text(a::k_dashboard_js, a::k_dashboard_js_size),
                   "text/javascript; charset=utf-8");
    case RouteId::kDashboardStyle:
      return Reply(text(a::k_dashboard_css, a::k_dashboard_css_size), "text/css; charset=utf-8");
    default:
      return Reply(text(a::k_index_html, a::k_index_html_size), "text/html; charset=utf-8");
  }
}

const std::vector<std::pair<std::string, std::string>>& SecurityHeaders() {
  static const std::vector<std::pair<std::string, std::string>> headers = {
      {"Content-Security-Policy",
       "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
       "connect-src 'self'; form-action 'none'; base-uri 'none'; frame-ancestors 'none'"},
      {"X-Content-Type-Options", "nosniff"},
      {"X-Frame-Options", "DENY"},
      {"Referrer-Policy", "no-referrer"},
      {"Cross-Origin-Resource-Policy", "same-origin"},
  };
  return headers;
}

const std::vector<std::pair<std::string, std::string>>& ApiSecurityHeaders() {
  static const std::vector<std::pair<std::string, std::string>> headers = {
      {"Content-Security-Policy", "default-src 'none'; frame-ancestors 'none'"},
      {"X-Content-Type-Options", "nosniff"},
      {"Cross-Origin-Resource-Policy", "same-origin"},
  };
  return headers;
}

bool IsDocumentRoute(RouteId route) {
  return route == RouteId::kDashboard || route == RouteId::kDashboardScript ||
         route == RouteId::kDashboardStyle || route == RouteId::kPlot;
}

}  // namespace bblib
