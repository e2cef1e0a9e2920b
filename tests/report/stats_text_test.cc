// The text report and the side-by-side comparison of `bblib stats` on a small hand-made case
// base (two sources, one real experience), and the text table's alignment.
#include "report/stats_text.h"

#include <gtest/gtest.h>

#include <regex>

namespace bblib::report {
namespace {

Experience Exp(const std::string& id, const std::string& setup, const std::string& source,
               double slope_x, double vx, double turn) {
  Experience e;
  e.experience_id = id;
  e.origin = "lib";
  e.configuration = "walk";
  e.setup = setup;
  e.source = source;
  e.state = {0, slope_x, 0, 0};
  e.performance.assign(10, PerformanceValue{1.0, kAbsent});
  e.performance[0].mean = vx;
  e.performance[2].mean = turn;
  e.committed_at_ms = 1;
  return e;
}

// a: e1 (sim, slope 0, vx 50), e2 (real, slope 0, vx 30); b: e3 (sim, slope 5, turn -4).
CaseBaseContent Content() {
  CaseBaseContent c;
  c.schema = ReferenceHexapodSchema();
  c.experiences = {Exp("e1", "sim", "a", 0, 50, 0), Exp("e2", "real", "a", 0, 30, 0),
                   Exp("e3", "sim", "b", 5, 0, -4)};
  return c;
}

StatsReport Report(const CaseBaseContent& c, const std::string& source) {
  Counts counts;
  counts.experiences = 3;
  return BuildStatsReport(c.schema, counts, &c, PoolEvaluations(c), {"", source}, {});
}

TEST(StatsTextTest, TableAlignsNumbersRight) {
  // Widths 4 and 2, two spaces between: an 8-dash rule; the header's padding is trimmed.
  EXPECT_EQ(TextTable({{"name", "n"}, {"a", "5"}, {"bb", "10"}}),
            "name  n\n--------\na      5\nbb    10\n");
}

TEST(StatsTextTest, ReportHasEverySection) {
  CaseBaseContent c = Content();
  std::string text = StatsReportText(Report(c, ""), "library x, case base hexapod");
  EXPECT_EQ(text.rfind("library x, case base hexapod\n", 0), 0u);
  // Per source: a has 2 experiences in 2 evaluations (walk/sim, walk/real) of 1 context.
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\na\s+2\s+0\s+2\s+0\s+2\s+1\n)"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\nb\s+1\s+0\s+1\s+0\s+1\s+1\n)"))) << text;
  EXPECT_NE(text.find("Action features"), std::string::npos);
  EXPECT_NE(text.find("Meta features"), std::string::npos);
  EXPECT_NE(text.find("Confidence: 3 of 3 evaluations have n < 5"), std::string::npos);
  // slope 0 has the real evaluation; slope 5 is sim only.
  EXPECT_NE(text.find("Contexts known only from simulation: 1 of 2 (50.0%)"), std::string::npos);
  EXPECT_TRUE(
      std::regex_search(text, std::regex(R"(turn_right\s+turn_rate\s+-2\s+1\s+-4\s+ok\s+walk)")))
      << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(turn_left\s+turn_rate\s+2\s+0\s+0\s+GAP)")))
      << text;
  EXPECT_NE(text.find("Growth: after 3 contributions"), std::string::npos);
}

TEST(StatsTextTest, ComparisonPutsSourcesSideBySide) {
  CaseBaseContent c = Content();
  std::string text = StatsComparisonText("source a", Report(c, "a"), "source b", Report(c, "b"));
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\s+source a\s+source b\n)"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\nexperiences\s+2\s+1\n)"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\nsim-only contexts\s+0.0%\s+100.0%\n)")))
      << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\nmoves turn_right\s+GAP\s+ok\n)"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex(R"(\nmedian velocity_x \[mm/s\]\s+40\s+0\n)")))
      << text;
}

}  // namespace
}  // namespace bblib::report
