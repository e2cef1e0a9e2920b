// The dashboard in a real headless browser (Debian's chromium) against an in-process server on
// an OS-chosen 127.0.0.1 port with the small library of maturity_fixture.h, a write and a read
// token: (1) --dump-dom after the page has loaded, filled and sent its query form (page mode
// ?query=...&submit=1, token in the #fragment), then --screenshot; (2) a live session over
// --remote-debugging-pipe: the counts follow experiences posted while the page is open, and a
// query typed into the form and submitted by a click shows its answer, and the heatmap follows
// the two state features chosen in the page. Skips only when chromium
// is absent. The screenshot goes to $BBLIB_DASHBOARD_SCREENSHOT when set (docs/img/dashboard.png
// is made so), else into a temporary directory.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "tests/server/chromium.h"
#include "tests/server/maturity_fixture.h"

namespace bblib {
namespace {

using testing::TestServer;

constexpr const char* kWrite = "write-secret";
constexpr const char* kRead = "read-secret";
// Exactly turn's context (ctx1) and turn rate: turn ranks first with similarity 1.
constexpr const char* kQuery =
    R"({"state": {"step_hazard": 0, "slope_x": 5, "slope_y": 0, "roughness": 0.1}, )"
    R"("task": {"turn_rate": 5}, "k": 2})";

std::string PercentEncode(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      char buffer[4];
      std::snprintf(buffer, sizeof(buffer), "%%%02X", c);
      out += buffer;
    }
  }
  return out;
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

HttpOptions Tokens() {
  HttpOptions http;
  http.token = kWrite;
  http.read_token = kRead;
  return http;
}

TEST(DashboardBrowserTest, ShowsCountsPlotsGapsAndTheAnsweredQuery) {
  std::string chromium = testing::FindChromium();
  if (chromium.empty())
    GTEST_SKIP() << "chromium is not installed (scripts/install-deps installs it)";
  TestServer server(Tokens());
  testing::SeedMaturityLibrary(server, kWrite);
  testing::TempDir dir;
  std::string url = "http://127.0.0.1:" + std::to_string(server.port()) +
                    "/?submit=1&query=" + PercentEncode(kQuery) + "#token=" + kRead;
  std::string dom_file = dir.File("dom.html");
  ASSERT_EQ(testing::RunChromium(chromium, dir.File("profile"),
                                 "--virtual-time-budget=10000 --dump-dom '" + url + "'", dom_file),
            0);
  std::string dom = testing::ReadFile(dom_file);
  ASSERT_NE(dom.find("data-loaded=\"true\""), std::string::npos) << dom.substr(0, 3000);
  // Counts of the case base row.
  std::smatch row;
  ASSERT_TRUE(
      std::regex_search(dom, row, std::regex("<tr data-casebase=\"hexapod\"[^>]*>(.*?)</tr>")));
  std::string cells = row[1];
  EXPECT_NE(cells.find("<td data-count=\"experiences\">4</td>"), std::string::npos) << cells;
  EXPECT_NE(cells.find("<td data-count=\"evaluations\">3</td>"), std::string::npos) << cells;
  EXPECT_NE(cells.find("<td data-count=\"configurations\">2</td>"), std::string::npos) << cells;
  // Every plot inline as SVG with its data marks, none failed.
  for (const char* plot : {"growth.svg", "boxplot-action.svg", "boxplot-meta.svg", "coverage.svg",
                           "histogram-slope_x.svg", "histogram-roughness.svg"}) {
    EXPECT_NE(dom.find(std::string("data-plot=\"") + plot + "\"><svg"), std::string::npos) << plot;
  }
  EXPECT_EQ(Count(dom, "<div class=\"plot\""), 8u);
  EXPECT_EQ(Count(dom, "class=\"error\""), 0u);
  EXPECT_NE(dom.find("data-bin=\"8\" data-count=\"3\""), std::string::npos);  // slope_x 0 deg
  // Gaps and the sim-only share.
  EXPECT_TRUE(
      std::regex_search(dom, std::regex("data-direction=\"backward\">walks backwards — GAP")));
  EXPECT_TRUE(
      std::regex_search(dom, std::regex("data-direction=\"turn_left\">turns left — yes: 1")));
  EXPECT_NE(dom.find("Contexts known only from simulation: 1 of 2 (50%)"), std::string::npos);
  // The query form was sent: the answer and its candidates.
  EXPECT_NE(dom.find("id=\"answer\" data-state=\"done\""), std::string::npos);
  EXPECT_NE(dom.find("choice: turn, similarity 1<"), std::string::npos);
  EXPECT_EQ(Count(dom, "<tr class=\"candidate\">"), 2u);
  EXPECT_NE(dom.find("<tr class=\"candidate\"><td>turn</td><td>1</td>"), std::string::npos);

  // Without the read token the page loads but says it cannot read the library.
  std::string bare = dir.File("bare.html");
  ASSERT_EQ(testing::RunChromium(chromium, dir.File("profile"),
                                 "--virtual-time-budget=5000 --dump-dom http://127.0.0.1:" +
                                     std::to_string(server.port()) + "/",
                                 bare),
            0);
  EXPECT_NE(testing::ReadFile(bare).find("cannot read the library: 401"), std::string::npos);

  // The screenshot for docs/.
  const char* target = std::getenv("BBLIB_DASHBOARD_SCREENSHOT");
  std::string png = target != nullptr ? target : dir.File("dashboard.png");
  std::filesystem::remove(png);
  ASSERT_EQ(testing::RunChromium(chromium, dir.File("profile"),
                                 "--hide-scrollbars --window-size=1400,3100 "
                                 "--virtual-time-budget=10000 --screenshot=" +
                                     png + " '" + url + "'",
                                 dir.File("shot.txt")),
            0);
  std::string image = testing::ReadFile(png);
  ASSERT_GT(image.size(), 20000u);
  EXPECT_EQ(image.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(DashboardBrowserTest, RefreshesAsExperiencesArriveAndAnswersTheTypedQuery) {
  std::string chromium = testing::FindChromium();
  if (chromium.empty())
    GTEST_SKIP() << "chromium is not installed (scripts/install-deps installs it)";
  TestServer server(Tokens());
  testing::SeedMaturityLibrary(server, kWrite);
  testing::TempDir dir;
  auto browser = testing::ChromiumSession::Start(chromium, dir.File("profile"));
  ASSERT_TRUE(browser) << "chromium did not start with --remote-debugging-pipe";
  std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/#token=" + kRead;
  ASSERT_TRUE(browser->Call("Page.navigate", {{"url", url}}).is_object());
  const std::string experiences =
      "document.querySelector('tr[data-casebase=\"hexapod\"] td[data-count=\"experiences\"]')";
  ASSERT_TRUE(browser->WaitFor(experiences + " && " + experiences + ".textContent === '4'", 15));
  ASSERT_TRUE(browser->WaitFor("document.querySelectorAll('.plot svg').length === 8", 15));
  // Two more experiences while the page is open: the counts and the statistics follow.
  auto client = server.Client();
  client.set_bearer_token_auth(kWrite);
  auto posted = client.Post(
      "/v1/casebases/hexapod/experiences",
      "{\"experiences\": [" + testing::MaturityExperience("e5", "turn", "real", "op3", 5, 0, -5) +
          ", " + testing::MaturityExperience("e6", "turn", "real", "op3", 5, 0, -5) + "]}",
      "application/json");
  ASSERT_EQ(posted->status, 201) << posted->body;
  EXPECT_TRUE(browser->WaitFor(experiences + ".textContent === '6'", 10))
      << browser->Evaluate(experiences + ".textContent");
  // turn now also turns right (-5 <= -2 deg/s), and ctx1 has a real evaluation.
  EXPECT_TRUE(browser->WaitFor(
      "document.querySelector('[data-direction=\"turn_right\"]').textContent.includes('yes: 1')",
      10));
  EXPECT_EQ(browser->Evaluate("document.getElementById('sim-only').textContent"),
            "Contexts known only from simulation: 0 of 2 (0%)");
  // The heatmap over two other state features, chosen in the page.
  ASSERT_EQ(
      browser->Evaluate(
          "const x = document.getElementById('heatmap-x'), y = "
          "document.getElementById('heatmap-y');"
          "x.value = 'slope_x'; y.value = 'roughness'; y.dispatchEvent(new Event('change')); true"),
      true);
  EXPECT_TRUE(browser->WaitFor(
      "document.querySelector('[data-plot=\"coverage.svg\"] svg title').textContent"
      ".endsWith('coverage of slope_x x roughness')",
      10))
      << browser->Evaluate(
             "document.querySelector('[data-plot=\"coverage.svg\"]').innerHTML"
             ".slice(0, 200)");
  // A query typed into the form and sent with the button: turning right in ctx1, which turn's
  // real evaluation (preferred over its sim one) matches exactly.
  std::string query = kQuery;
  const std::string right = "\"turn_rate\": 5";
  query.replace(query.find(right), right.size(), "\"turn_rate\": -5");
  nlohmann::json typed = browser->Evaluate(
      "document.getElementById('query-body').value = " + nlohmann::json(query).dump() +
      "; document.getElementById('query-submit').click(); true");
  ASSERT_EQ(typed, true);
  ASSERT_TRUE(browser->WaitFor(
      "document.getElementById('answer').getAttribute('data-state') === 'done'", 10));
  EXPECT_EQ(browser->Evaluate("document.getElementById('answer-choice').textContent"),
            "choice: turn, similarity 1");
  EXPECT_EQ(browser->Evaluate("document.querySelectorAll('#candidates tr.candidate').length"), 2);
  EXPECT_EQ(browser->Evaluate("document.querySelector('#candidates tr.candidate td:nth-child(5)')"
                              ".textContent"),
            "real");
}

}  // namespace
}  // namespace bblib
