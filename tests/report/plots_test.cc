#include "report/plots.h"

#include <gtest/gtest.h>

#include <regex>
#include <vector>

#include "report/svg.h"

namespace bblib::report {
namespace {

// Well-formedness: every element is closed in order (a small XML tag checker).
bool WellFormed(const std::string& xml) {
  std::vector<std::string> open;
  std::regex tag("<(/?)([a-zA-Z]+)[^>]*?(/?)>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    if (m[1] == "/") {
      if (open.empty() || open.back() != m[2]) return false;
      open.pop_back();
    } else if (m[3] != "/") {
      open.push_back(m[2]);
    }
  }
  return open.empty() && xml.rfind("<svg", 0) == 0;
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

EvaluationRecord Eval(const Schema& schema, std::vector<double> state, std::int64_t n, double v) {
  EvaluationRecord e;
  e.configuration = "c";
  e.setup = "sim";
  e.context = Context::Discretize(schema, state);
  e.stats.n = n;
  e.stats.features.resize(schema.performance.size());
  for (std::int64_t i = 0; i < n; ++i) {
    e.stats.features[0].Add(v + static_cast<double>(i));
    e.stats.features[7].Add(0.5 + 0.1 * static_cast<double>(i));
  }
  return e;
}

TEST(PlotsTest, NiceTicksAndEscaping) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(-40, 40, 4), (std::vector<double>{-40, -20, 0, 20, 40}));
  EXPECT_EQ(XmlEscape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

TEST(PlotsTest, PlotsAreWellFormedWithTheExpectedElements) {
  Schema schema = ReferenceHexapodSchema();
  std::vector<EvaluationRecord> evals = {Eval(schema, {0, 0, 0, 0.1}, 3, 40),
                                         Eval(schema, {0.1, 5, 0, 0.2}, 2, 60),
                                         Eval(schema, {0.1, 10, 0, 0.2}, 1, 80)};
  Maturity m = ComputeMaturity(schema, evals);
  std::string histogram = HistogramSvg(m.histograms[1], "hexapod");  // slope_x: 3 bins visited
  EXPECT_TRUE(WellFormed(histogram)) << histogram;
  EXPECT_EQ(Count(histogram, "class=\"bar\""), 3u);
  EXPECT_NE(histogram.find("slope_x [deg]"), std::string::npos);
  std::string action = BoxPlotsSvg(schema, m.boxplots, PerformanceKind::kAction);
  EXPECT_TRUE(WellFormed(action));
  EXPECT_EQ(Count(action, "class=\"box\""), 1u);  // only velocity_x has data
  EXPECT_EQ(Count(action, "no data"), 4u);
  std::string meta = BoxPlotsSvg(schema, m.boxplots, PerformanceKind::kMeta);
  EXPECT_TRUE(WellFormed(meta));
  EXPECT_NE(meta.find("data-feature=\"epd\""), std::string::npos);
  std::string heatmap = CoverageHeatmapSvg(schema, evals, 0, 1);
  EXPECT_TRUE(WellFormed(heatmap));
  EXPECT_EQ(Count(heatmap, "class=\"cell\""), 3u);
  EXPECT_EQ(Count(heatmap, "<rect"), 1u + 31u * 17u);  // background + every cell
  std::vector<GrowthPoint> growth = {{1, 1, 3, 1, 1}, {2, 2, 5, 2, 2}, {3, 3, 6, 3, 3}};
  std::string curve = GrowthSvg(growth, "hexapod");
  EXPECT_TRUE(WellFormed(curve));
  EXPECT_EQ(Count(curve, "<polyline"), 2u);
}

}  // namespace
}  // namespace bblib::report
