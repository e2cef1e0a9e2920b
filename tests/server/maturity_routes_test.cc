// GET .../stats and GET .../plots/{name} on the small library of maturity_fixture.h (every
// expected number is worked out there and in the comments), the dashboard's assets with the
// read token and the Host check, and `bblib stats` with its filters and comparisons on the same
// library file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/server/maturity_fixture.h"

namespace bblib {
namespace {

using nlohmann::json;
using testing::TestServer;

const std::string kCb = "/v1/casebases/hexapod";

json Get(TestServer& server, const std::string& path) {
  auto r = server.Client().Get(path);
  EXPECT_TRUE(r);
  if (!r) return json();
  EXPECT_EQ(r->status, 200) << path << ": " << r->body;
  return json::parse(r->body);
}

const json& Named(const json& list, const std::string& key, const std::string& name) {
  for (const auto& item : list) {
    if (item[key] == name) return item;
  }
  ADD_FAILURE() << "no " << name;
  static const json none;
  return none;
}

TEST(StatsRouteTest, CountsPerSetupAndSourceConfidenceSimShareGapsTopContexts) {
  TestServer server;
  testing::SeedMaturityLibrary(server);
  json s = Get(server, kCb + "/stats");
  EXPECT_EQ(s["counts"]["configurations"], 2);
  EXPECT_EQ(s["counts"]["contexts"], 2);
  EXPECT_EQ(s["counts"]["evaluations"], 3);
  EXPECT_EQ(s["counts"]["experiences"], 4);
  const json& sim = Named(s["per_setup"], "name", "sim");
  EXPECT_EQ(sim["experiences"], 3);
  EXPECT_EQ(sim["evaluations"], 2);
  EXPECT_EQ(sim["contexts"], 2);
  EXPECT_EQ(Named(s["per_setup"], "name", "real")["contributions"], 1);
  EXPECT_EQ(Named(s["per_source"], "name", "op1")["evaluations"], 1);
  const json& op2 = Named(s["per_source"], "name", "op2");
  EXPECT_EQ(op2["experiences"], 2);
  EXPECT_EQ(op2["evaluations"], 2);
  EXPECT_EQ(op2["contexts"], 2);
  // Confidence: n = 2, 1, 1, all below 5; velocity_x's SE only for walk/sim: 10 / sqrt(2).
  EXPECT_EQ(s["confidence"]["low_n"], 3);
  const json& vx = Named(s["confidence"]["features"], "feature", "velocity_x");
  EXPECT_EQ(vx["count"], 1);
  EXPECT_NEAR(vx["max_se"].get<double>(), 10 / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(Get(server, kCb + "/stats?min_n=2")["confidence"]["low_n"], 2);
  // ctx0 has a real evaluation, ctx1 (slope_x 5) is known from simulation only.
  EXPECT_EQ(s["sim_only"]["contexts"], 2);
  EXPECT_EQ(s["sim_only"]["sim_only"], 1);
  EXPECT_DOUBLE_EQ(s["sim_only"]["share"].get<double>(), 0.5);
  // Gaps: walk goes forwards (60, 40 >= 20 mm/s), turn turns left (5 >= 2 deg/s), no more.
  const json& forward = Named(s["gaps"], "direction", "forward");
  EXPECT_EQ(forward["gap"], false);
  EXPECT_EQ(forward["examples"], json::array({"walk"}));
  EXPECT_EQ(Named(s["gaps"], "direction", "turn_left")["examples"], json::array({"turn"}));
  for (const char* d : {"backward", "sideways_left", "sideways_right", "turn_right"}) {
    EXPECT_EQ(Named(s["gaps"], "direction", d)["gap"], true) << d;
  }
  EXPECT_DOUBLE_EQ(Named(s["gaps"], "direction", "backward")["threshold"].get<double>(), -20);
  EXPECT_DOUBLE_EQ(Named(s["gaps"], "direction", "backward")["extreme"].get<double>(), 0);
  // Most visited: ctx0 (3 contributions, 2 evaluations, real), then ctx1.
  ASSERT_EQ(s["top_contexts"].size(), 2u);
  EXPECT_EQ(s["top_contexts"][0]["contributions"], 3);
  EXPECT_EQ(s["top_contexts"][0]["evaluations"], 2);
  EXPECT_EQ(s["top_contexts"][0]["real"], true);
  EXPECT_DOUBLE_EQ(s["top_contexts"][0]["values"]["roughness"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(s["top_contexts"][1]["values"]["slope_x"].get<double>(), 5);
  EXPECT_EQ(Get(server, kCb + "/stats?top=1")["top_contexts"].size(), 1u);
  // Box plot of velocity_x over the means 0, 40, 60: q1 20, median 40, q3 50.
  const json& box = Named(s["boxplots"], "feature", "velocity_x");
  EXPECT_DOUBLE_EQ(box["q1"].get<double>(), 20);
  EXPECT_DOUBLE_EQ(box["median"].get<double>(), 40);
  EXPECT_DOUBLE_EQ(box["q3"].get<double>(), 50);
  // Growth: one point per experience, ending at 2 contexts and 3 evaluations.
  ASSERT_EQ(s["growth"].size(), 4u);
  EXPECT_EQ(s["growth"][3]["contexts"], 2);
  EXPECT_EQ(s["growth"][3]["evaluations"], 3);
}

TEST(StatsRouteTest, FiltersBySourceAndSetup) {
  TestServer server;
  testing::SeedMaturityLibrary(server);
  json op1 = Get(server, kCb + "/stats?source=op1");
  EXPECT_EQ(op1["filter"]["source"], "op1");
  EXPECT_EQ(op1["counts"]["experiences"], 4);  // the case base's
  EXPECT_EQ(op1["selection"]["experiences"], 2);
  EXPECT_EQ(op1["selection"]["evaluations"], 1);
  EXPECT_EQ(op1["selection"]["contexts"], 1);
  EXPECT_EQ(Named(op1["gaps"], "direction", "turn_left")["gap"], true);  // turn is op2's
  EXPECT_EQ(op1["histograms"][1]["experiences"][8], 2);  // slope_x bin 8 (0 deg): e1, e2
  json real = Get(server, kCb + "/stats?setup=real");
  EXPECT_EQ(real["selection"]["evaluations"], 1);
  EXPECT_EQ(real["sim_only"]["sim_only"], 0);
  json both = Get(server, kCb + "/stats?setup=sim&source=op2");
  EXPECT_EQ(both["selection"]["experiences"], 1);  // e4
  EXPECT_EQ(both["per_source"].size(), 1u);
  // Bad parameters name themselves; an unknown case base is 404.
  auto bad = server.Client().Get(kCb + "/stats?min_n=0");
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["error"]["details"]["field"], "min_n");
  EXPECT_EQ(server.Client().Get("/v1/casebases/nope/stats")->status, 404);
}

TEST(StatsRouteTest, FollowsEveryWriteAtOnce) {
  // The report cache (server/dashboard_routes.cc) is keyed by the counts: a write that adds a
  // contribution is seen by the next request, though it comes within the cache's TTL.
  TestServer server;
  testing::SeedMaturityLibrary(server);
  EXPECT_EQ(Get(server, kCb + "/stats")["counts"]["experiences"], 4);
  EXPECT_NE(server.Client()
                .Get(kCb + "/plots/histogram-slope_x.svg")
                ->body.find("data-bin=\"9\" data-count=\"1\""),
            std::string::npos);
  auto r = server.Client().Post(kCb + "/experiences",
                                testing::MaturityExperience("e5", "turn", "sim", "op3", 5, -50, 0),
                                "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  json s = Get(server, kCb + "/stats");
  EXPECT_EQ(s["counts"]["experiences"], 5);
  // e5 joins e4 (turn/ctx1/sim): velocity_x mean (0 - 50) / 2 = -25 <= -20 mm/s.
  EXPECT_EQ(Named(s["gaps"], "direction", "backward")["gap"], false);
  std::string histogram = server.Client().Get(kCb + "/plots/histogram-slope_x.svg")->body;
  EXPECT_NE(histogram.find("data-bin=\"9\" data-count=\"2\""), std::string::npos);
}

TEST(PlotRouteTest, ServesEachPlotAsSvgWithTheLibrarysNumbers) {
  TestServer server;
  testing::SeedMaturityLibrary(server);
  auto client = server.Client();
  for (const char* name : {"growth.svg", "boxplot-action.svg", "boxplot-meta.svg", "coverage.svg",
                           "histogram-step_hazard.svg", "histogram-slope_x.svg",
                           "histogram-slope_y.svg", "histogram-roughness.svg"}) {
    auto r = client.Get(kCb + "/plots/" + name);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << name << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/svg+xml") << name;
    EXPECT_EQ(r->body.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << name;
    EXPECT_NE(r->body.find("</svg>"), std::string::npos) << name;
  }
  std::string histogram = client.Get(kCb + "/plots/histogram-slope_x.svg")->body;
  EXPECT_NE(histogram.find("data-bin=\"8\" data-count=\"3\""), std::string::npos);
  EXPECT_NE(histogram.find("data-bin=\"9\" data-count=\"1\""), std::string::npos);
  std::string op1 = client.Get(kCb + "/plots/histogram-slope_x.svg?source=op1")->body;
  EXPECT_NE(op1.find("data-bin=\"8\" data-count=\"2\""), std::string::npos);
  EXPECT_EQ(op1.find("data-bin=\"9\""), std::string::npos);
  std::string box = client.Get(kCb + "/plots/boxplot-action.svg")->body;
  EXPECT_NE(box.find("data-feature=\"velocity_x\" data-median=\"40\""), std::string::npos);
  std::string heat = client.Get(kCb + "/plots/coverage.svg?x=slope_x&y=roughness")->body;
  EXPECT_NE(heat.find("slope_x × roughness"), std::string::npos);
  EXPECT_NE(heat.find("class=\"cell\" data-count=\"3\""), std::string::npos);
  EXPECT_NE(heat.find("class=\"cell\" data-count=\"1\""), std::string::npos);
  EXPECT_EQ(client.Get(kCb + "/plots/coverage.svg?x=nope")->status, 422);
  EXPECT_EQ(client.Get(kCb + "/plots/histogram-nope.svg")->status, 404);
  EXPECT_EQ(client.Get(kCb + "/plots/pie.svg")->status, 404);
  EXPECT_EQ(client.Get("/v1/casebases/nope/plots/growth.svg")->status, 404);
}

TEST(DashboardAssetsTest, PageNeedsNoTokenDataDoesAndHostIsChecked) {
  HttpOptions http;
  http.token = "write-secret";
  http.read_token = "read-secret";
  TestServer server(http);
  auto client = server.Client();
  for (auto [path, type] : {std::pair<const char*, const char*>{"/", "text/html"},
                            {"/dashboard.js", "text/javascript"},
                            {"/dashboard.css", "text/css"}}) {
    auto r = client.Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("Content-Type").rfind(type, 0), 0u) << path;
    // Self-contained: nothing is loaded from elsewhere.
    EXPECT_EQ(r->body.find("http://"), std::string::npos) << path;
    EXPECT_EQ(r->body.find("https://"), std::string::npos) << path;
    std::string csp = r->get_header_value("Content-Security-Policy");
    EXPECT_NE(csp.find("default-src 'none'"), std::string::npos) << csp;
    EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << csp;
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
    EXPECT_EQ(r->get_header_value("X-Frame-Options"), "DENY");
  }
  std::string page = client.Get("/")->body;
  EXPECT_NE(page.find("<script src=\"/dashboard.js\""), std::string::npos);
  EXPECT_NE(page.find("id=\"query-form\""), std::string::npos);
  // The data routes still need the read token; the plots too.
  EXPECT_EQ(client.Get(kCb + "/stats")->status, 401);
  EXPECT_EQ(client.Get(kCb + "/plots/growth.svg")->status, 401);
  client.set_bearer_token_auth("read-secret");
  EXPECT_EQ(client.Get(kCb + "/plots/growth.svg")->status, 200);
  auto stats = client.Get(kCb + "/stats");
  EXPECT_EQ(stats->status, 200);
  // An API answer is never rendered: the strict policy, nosniff and same-origin, nothing else
  // (docs/server.md "Security headers"); the plots are documents and keep the full set.
  auto expect_api_headers = [](const httplib::Result& r, const std::string& what) {
    ASSERT_TRUE(r) << what;
    EXPECT_EQ(r->get_header_value("Content-Security-Policy"),
              "default-src 'none'; frame-ancestors 'none'") << what;
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff") << what;
    EXPECT_EQ(r->get_header_value("Cross-Origin-Resource-Policy"), "same-origin") << what;
    EXPECT_FALSE(r->has_header("X-Frame-Options")) << what;
    EXPECT_FALSE(r->has_header("Referrer-Policy")) << what;
  };
  expect_api_headers(stats, "stats");
  expect_api_headers(client.Get("/v1/health"), "health");
  expect_api_headers(client.Get("/metrics"), "metrics");
  expect_api_headers(client.Get("/v1/no-such-route"), "404");
  expect_api_headers(client.Post(kCb + "/query", "{", "application/json"), "400");
  auto plot = client.Get(kCb + "/plots/growth.svg");
  ASSERT_TRUE(plot);
  EXPECT_NE(plot->get_header_value("Content-Security-Policy").find("script-src 'self'"),
            std::string::npos);
  EXPECT_EQ(plot->get_header_value("X-Frame-Options"), "DENY");
  EXPECT_EQ(plot->get_header_value("Referrer-Policy"), "no-referrer");
  // The page is not served to a foreign Host (DNS rebinding).
  std::string raw = server.Raw("GET / HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(raw.rfind("HTTP/1.1 403", 0), 0u) << raw.substr(0, 200);
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun Bblib(const testing::TempDir& dir, const std::string& args) {
  std::string out = dir.File("out.txt"), err = dir.File("err.txt");
  int raw = std::system(
      (std::string(BBLIB_BIN_DIR) + "/bblib " + args + " >" + out + " 2>" + err).c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, testing::ReadFile(out), testing::ReadFile(err)};
}

TEST(StatsCliTest, TextJsonFiltersAndComparisons) {
  testing::TempDir dir;
  std::string db = dir.File("a.db"), other = dir.File("b.db");
  {
    TestServer server({}, {}, db);
    testing::SeedMaturityLibrary(server);
    server.Shutdown();
  }
  std::filesystem::copy_file(db, other);
  ASSERT_EQ(Bblib(dir, "forget --db " + other + " --source op2").code, 0);

  CliRun text = Bblib(dir, "stats --db " + db);
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* section : {"Per setup:", "Per source:", "Action features", "Meta features",
                              "Confidence: 3 of 3 evaluations have n < 5",
                              "Contexts known only from simulation: 1 of 2 (50.0%)",
                              "Most visited contexts:", "Growth: after 4 contributions"}) {
    EXPECT_NE(text.out.find(section), std::string::npos) << section << "\n" << text.out;
  }
  EXPECT_TRUE(
      std::regex_search(text.out, std::regex(R"(backward\s+velocity_x\s+-20\s+0\s+0\s+GAP)")))
      << text.out;
  EXPECT_TRUE(
      std::regex_search(text.out, std::regex(R"(turn_left\s+turn_rate\s+2\s+1\s+5\s+ok\s+turn)")))
      << text.out;

  CliRun op1 = Bblib(dir, "stats --json --db " + db + " --source op1 --min-n 2 --top 1");
  ASSERT_EQ(op1.code, 0) << op1.err;
  json j = json::parse(op1.out);
  EXPECT_EQ(j["selection"]["experiences"], 2);
  EXPECT_EQ(j["confidence"]["low_n"], 0);  // walk/sim has n 2
  EXPECT_EQ(j["top_contexts"].size(), 1u);

  CliRun sources = Bblib(dir, "stats --json --db " + db + " --source op1 --compare-source op2");
  ASSERT_EQ(sources.code, 0) << sources.err;
  json c = json::parse(sources.out);
  EXPECT_EQ(c["left"]["label"], "source op1");
  EXPECT_EQ(c["right"]["label"], "source op2");
  EXPECT_EQ(c["right"]["stats"]["selection"]["experiences"], 2);
  EXPECT_EQ(Named(c["left"]["stats"]["gaps"], "direction", "turn_left")["gap"], true);
  EXPECT_EQ(Named(c["right"]["stats"]["gaps"], "direction", "turn_left")["gap"], false);
  CliRun side = Bblib(dir, "stats --db " + db + " --source op1 --compare-source op2");
  ASSERT_EQ(side.code, 0) << side.err;
  EXPECT_TRUE(std::regex_search(side.out, std::regex(R"(moves turn_left\s+GAP\s+ok)"))) << side.out;
  EXPECT_TRUE(std::regex_search(side.out, std::regex(R"(experiences\s+2\s+2)"))) << side.out;

  CliRun libraries = Bblib(dir, "stats --json --db " + db + " --compare " + other);
  ASSERT_EQ(libraries.code, 0) << libraries.err;
  json l = json::parse(libraries.out);
  EXPECT_EQ(l["left"]["stats"]["counts"]["experiences"], 4);
  EXPECT_EQ(l["right"]["stats"]["counts"]["experiences"], 2);  // op2 forgotten
  EXPECT_EQ(l["right"]["stats"]["sim_only"]["share"], 1.0);    // e3 (real) was op2's
  CliRun both = Bblib(dir, "stats --db " + db + " --compare " + other + " --compare-source op1");
  EXPECT_EQ(both.code, 1);
  EXPECT_NE(both.err.find("--compare"), std::string::npos) << both.err;
  EXPECT_EQ(Bblib(dir, "stats --db " + db + " --min-n 0").code, 1);
}

TEST(PlotCliTest, WritesEveryPlotForTheSelection) {
  testing::TempDir dir;
  std::string db = dir.File("a.db");
  {
    TestServer server({}, {}, db);
    testing::SeedMaturityLibrary(server);
    server.Shutdown();
  }
  std::string out = dir.File("plots");
  CliRun plot =
      Bblib(dir, "plot --db " + db + " --out " + out + " --source op1 --heatmap slope_x,roughness");
  ASSERT_EQ(plot.code, 0) << plot.err;
  for (const char* name :
       {"histogram-step_hazard", "histogram-slope_x", "histogram-slope_y", "histogram-roughness",
        "boxplot-action", "boxplot-meta", "coverage-slope_x-roughness", "growth"}) {
    std::string file = out + "/hexapod-" + name + ".svg";
    ASSERT_TRUE(std::filesystem::exists(file)) << file << "\n" << plot.out;
    EXPECT_EQ(testing::ReadFile(file).rfind("<svg", 0), 0u) << file;
  }
  // op1's two experiences only: slope_x bin 8 holds 2, bin 9 (turn's) nothing.
  std::string histogram = testing::ReadFile(out + "/hexapod-histogram-slope_x.svg");
  EXPECT_NE(histogram.find("data-bin=\"8\" data-count=\"2\""), std::string::npos);
  EXPECT_EQ(histogram.find("data-bin=\"9\""), std::string::npos);
  std::string heat = testing::ReadFile(out + "/hexapod-coverage-slope_x-roughness.svg");
  EXPECT_EQ(Count(heat, "class=\"cell\""), 1u);
  EXPECT_EQ(Bblib(dir, "plot --db " + db + " --out " + out + " --heatmap slope_x").code, 1);
}

}  // namespace
}  // namespace bblib
