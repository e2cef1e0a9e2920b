// Metrics::Render's text (Prometheus exposition format 0.0.4): requests by route, method and
// status in that order, each route's latency histogram, whatever order the requests came in.
#include "server/metrics.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace bblib {
namespace {

std::string Lines(const std::string& text, const std::string& prefix) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (line.rfind(prefix, 0) == 0) out += line + "\n";
    start = end + 1;
  }
  return out;
}

TEST(MetricsTest, RequestsAreRenderedByRouteMethodAndStatus) {
  Metrics metrics;
  // Out of order on purpose: routes, methods and statuses each come in a mixed order, and a
  // route sorts by bytes ("/v1/b" < "/v1/ba" < "unmatched"; upper case before lower case).
  metrics.ObserveRequest("unmatched", "GET", 404, 0.0001);
  metrics.ObserveRequest("/v1/ba", "POST", 201, 0.003);
  metrics.ObserveRequest("/v1/b", "POST", 409, 0.02);
  metrics.ObserveRequest("/v1/b", "GET", 200, 0.0002);
  metrics.ObserveRequest("/v1/b", "DELETE", 200, 3.0);
  metrics.ObserveRequest("/v1/b", "GET", 200, 0.0004);
  metrics.ObserveRequest("/v1/b", "POST", 201, 0.0006);
  metrics.ObserveRequest("/v1/B", "GET", 200, 0.0005);
  const std::string text = metrics.Render();
  EXPECT_EQ(Lines(text, "bblib_http_requests_total{"),
            "bblib_http_requests_total{route=\"/v1/B\",method=\"GET\",status=\"200\"} 1\n"
            "bblib_http_requests_total{route=\"/v1/b\",method=\"DELETE\",status=\"200\"} 1\n"
            "bblib_http_requests_total{route=\"/v1/b\",method=\"GET\",status=\"200\"} 2\n"
            "bblib_http_requests_total{route=\"/v1/b\",method=\"POST\",status=\"201\"} 1\n"
            "bblib_http_requests_total{route=\"/v1/b\",method=\"POST\",status=\"409\"} 1\n"
            "bblib_http_requests_total{route=\"/v1/ba\",method=\"POST\",status=\"201\"} 1\n"
            "bblib_http_requests_total{route=\"unmatched\",method=\"GET\",status=\"404\"} 1\n");
  // One histogram per route, in route order; /v1/b's 5 requests: 0.0002 and 0.0004 by 0.0005,
  // 0.0006 by 0.001, 0.02 by 0.025, 3.0 only in +Inf.
  EXPECT_EQ(Lines(text, "bblib_http_request_duration_seconds_count"),
            "bblib_http_request_duration_seconds_count{route=\"/v1/B\"} 1\n"
            "bblib_http_request_duration_seconds_count{route=\"/v1/b\"} 5\n"
            "bblib_http_request_duration_seconds_count{route=\"/v1/ba\"} 1\n"
            "bblib_http_request_duration_seconds_count{route=\"unmatched\"} 1\n");
  const std::string b = Lines(text, "bblib_http_request_duration_seconds_bucket{route=\"/v1/b\"");
  EXPECT_NE(b.find("le=\"0.00025\"} 1\n"), std::string::npos) << b;
  EXPECT_NE(b.find("le=\"5e-04\"} 2\n"), std::string::npos) << b;
  EXPECT_NE(b.find("le=\"0.001\"} 3\n"), std::string::npos) << b;
  EXPECT_NE(b.find("le=\"0.025\"} 4\n"), std::string::npos) << b;
  EXPECT_NE(b.find("le=\"2.5\"} 4\n"), std::string::npos) << b;
  EXPECT_NE(b.find("le=\"+Inf\"} 5\n"), std::string::npos) << b;
  // The series keep their place after more requests (nothing is added twice).
  metrics.ObserveRequest("/v1/b", "GET", 200, 0.0002);
  EXPECT_NE(metrics.Render().find(
                "bblib_http_requests_total{route=\"/v1/b\",method=\"GET\",status=\"200\"} 3\n"
                "bblib_http_requests_total{route=\"/v1/b\",method=\"POST\",status=\"201\"} 1\n"),
            std::string::npos);
}

TEST(MetricsTest, BatchesAreRenderedAsSizeAndCommitDurationHistograms) {
  Metrics metrics;
  metrics.ObserveBatch(3, 0.0004);
  metrics.ObserveBatch(20, 0.003);
  metrics.ObserveBatch(200, 0.04);
  const std::string text = metrics.Render();
  EXPECT_EQ(Lines(text, "bblib_group_commit_batch_size_"),
            "bblib_group_commit_batch_size_bucket{le=\"1\"} 0\n"
            "bblib_group_commit_batch_size_bucket{le=\"2\"} 0\n"
            "bblib_group_commit_batch_size_bucket{le=\"4\"} 1\n"
            "bblib_group_commit_batch_size_bucket{le=\"8\"} 1\n"
            "bblib_group_commit_batch_size_bucket{le=\"16\"} 1\n"
            "bblib_group_commit_batch_size_bucket{le=\"32\"} 2\n"
            "bblib_group_commit_batch_size_bucket{le=\"64\"} 2\n"
            "bblib_group_commit_batch_size_bucket{le=\"128\"} 2\n"
            "bblib_group_commit_batch_size_bucket{le=\"256\"} 3\n"
            "bblib_group_commit_batch_size_bucket{le=\"+Inf\"} 3\n"
            "bblib_group_commit_batch_size_sum 223\n"
            "bblib_group_commit_batch_size_count 3\n");
  EXPECT_EQ(Lines(text, "bblib_commit_duration_seconds_"),
            "bblib_commit_duration_seconds_bucket{le=\"1e-04\"} 0\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.00025\"} 0\n"
            "bblib_commit_duration_seconds_bucket{le=\"5e-04\"} 1\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.001\"} 1\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.0025\"} 1\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.005\"} 2\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.01\"} 2\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.025\"} 2\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.05\"} 3\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.1\"} 3\n"
            "bblib_commit_duration_seconds_bucket{le=\"0.5\"} 3\n"
            "bblib_commit_duration_seconds_bucket{le=\"2.5\"} 3\n"
            "bblib_commit_duration_seconds_bucket{le=\"+Inf\"} 3\n"
            "bblib_commit_duration_seconds_sum 0.0434\n"
            "bblib_commit_duration_seconds_count 3\n");
  EXPECT_NE(text.find("# TYPE bblib_commit_duration_seconds histogram\n"), std::string::npos);
}

TEST(MetricsTest, LibraryCountsAreGaugesByCaseBaseAndNoneWhenUncounted) {
  Counts a;
  a.behaviors = 2;
  a.configurations = 3;
  a.contexts = 4;
  a.evaluations = 5;
  a.experiences = 60;
  a.aggregates = 7;
  a.failures = 8;
  Counts b;
  b.experiences = 1;
  std::vector<std::pair<std::string, Counts>> casebases = {{"hexapod", a}, {"odd \"name\"", b}};
  const std::string text = Metrics::RenderLibrary(&casebases);
  EXPECT_EQ(Lines(text, "bblib_library_up"), "bblib_library_up 1\n");
  EXPECT_EQ(Lines(text, "bblib_library_experiences"),
            "bblib_library_experiences{casebase=\"hexapod\"} 60\n"
            "bblib_library_experiences{casebase=\"odd \\\"name\\\"\"} 1\n");
  EXPECT_EQ(Lines(text, "bblib_library_behaviors{"),
            "bblib_library_behaviors{casebase=\"hexapod\"} 2\n"
            "bblib_library_behaviors{casebase=\"odd \\\"name\\\"\"} 0\n");
  for (const char* kind :
       {"configurations{casebase=\"hexapod\"} 3", "contexts{casebase=\"hexapod\"} 4",
        "evaluations{casebase=\"hexapod\"} 5", "aggregates{casebase=\"hexapod\"} 7",
        "failures{casebase=\"hexapod\"} 8"}) {
    EXPECT_NE(text.find(std::string("\nbblib_library_") + kind + "\n"), std::string::npos) << kind;
  }
  EXPECT_NE(text.find("# TYPE bblib_library_evaluations gauge\n"), std::string::npos);
  // Uncounted (the database is down): up 0 and no counts at all, not stale ones.
  const std::string down = Metrics::RenderLibrary(nullptr);
  EXPECT_EQ(Lines(down, "bblib_library_up"), "bblib_library_up 0\n");
  EXPECT_EQ(down.find("bblib_library_experiences"), std::string::npos);
}

// The synchronous mode (--sync) appears once set, as one gauge with the mode as its label, after
// the histograms; a Metrics without it (PostgreSQL, the in-process tests) renders no such series.
TEST(MetricsTest, TheSynchronousModeIsRenderedOnceSet) {
  Metrics metrics;
  EXPECT_EQ(metrics.Render().find("bblib_library_synchronous"), std::string::npos);
  metrics.SetSynchronous("normal");
  const std::string text = metrics.Render();
  EXPECT_EQ(Lines(text, "bblib_library_synchronous"),
            "bblib_library_synchronous{mode=\"normal\"} 1\n");
  EXPECT_NE(text.find("# TYPE bblib_library_synchronous gauge\nbblib_library_synchronous{"),
            std::string::npos)
      << text;
  EXPECT_GT(text.find("bblib_library_synchronous{"),
            text.find("bblib_commit_duration_seconds_count"));
}

}  // namespace
}  // namespace bblib
