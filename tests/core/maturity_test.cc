#include "core/maturity.h"

#include <gtest/gtest.h>

namespace bblib {
namespace {

EvaluationRecord Eval(const Schema& schema, std::vector<double> state, std::int64_t n,
                      double velocity_x) {
  EvaluationRecord e;
  e.configuration = "c";
  e.setup = "sim";
  e.context = Context::Discretize(schema, state);
  e.stats.n = n;
  e.stats.features.resize(schema.performance.size());
  for (std::int64_t i = 0; i < n; ++i) e.stats.features[0].Add(velocity_x);
  return e;
}

TEST(MaturityTest, QuartilesByLinearInterpolation) {
  // Hand-computed type-7 quartiles of 1..8: h = 7p.
  std::vector<double> v = {1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 2.75);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 4.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.75), 6.25);
  EXPECT_DOUBLE_EQ(Quantile({5}, 0.75), 5);
}

TEST(MaturityTest, BoxPlotOutliersBeyondOneAndAHalfIqr) {
  PerformanceFeature f{"velocity_x", "mm/s", -200, 200, PerformanceKind::kAction,
                       Optimum::kNone, {}};
  BoxPlot box = ComputeBoxPlot(f, {10, 12, 11, 13, 12, 100, -50});
  // sorted: -50 10 11 12 12 13 100; q1 = 10.5, q3 = 12.5, IQR 2, fences 7.5 and 15.5.
  EXPECT_DOUBLE_EQ(box.q1, 10.5);
  EXPECT_DOUBLE_EQ(box.median, 12);
  EXPECT_DOUBLE_EQ(box.q3, 12.5);
  EXPECT_EQ(box.outliers, (std::vector<double>{-50, 100}));
  EXPECT_DOUBLE_EQ(box.whisker_low, 10);
  EXPECT_DOUBLE_EQ(box.whisker_high, 13);
  EXPECT_DOUBLE_EQ(box.min, -50);
  EXPECT_DOUBLE_EQ(box.max, 100);
}

TEST(MaturityTest, HistogramsAndCoverage) {
  Schema schema = ReferenceHexapodSchema();
  std::vector<EvaluationRecord> evals = {
      Eval(schema, {0, 0, 0, 0}, 3, 50),
      Eval(schema, {0, 5, 0, 0}, 2, 60),
      Eval(schema, {0.1, 5, 0, 0.5}, 1, 70),
  };
  evals.push_back(Eval(schema, {0, 0, 0, 0}, 4, 40));  // same context, another configuration
  Maturity m = ComputeMaturity(schema, evals);
  const auto& hazard = m.histograms[0];
  ASSERT_EQ(hazard.centers.size(), 31u);
  EXPECT_EQ(hazard.experiences[15], 9);   // bin of 0.0: 3 + 2 + 4
  EXPECT_EQ(hazard.evaluations[15], 3);
  EXPECT_EQ(hazard.experiences[20], 1);   // bin of 0.1
  EXPECT_EQ(m.coverage.features[0].visited, 2);
  EXPECT_EQ(m.coverage.features[0].bins, 31);
  EXPECT_EQ(m.coverage.features[1].visited, 2);   // slope_x 0 and 5
  EXPECT_EQ(m.coverage.features[2].visited, 1);
  EXPECT_EQ(m.coverage.visited_contexts, 3);
  EXPECT_DOUBLE_EQ(m.coverage.joint_bins, 31.0 * 17 * 17 * 11);
  EXPECT_EQ(m.boxplots[0].count, 4);
  EXPECT_DOUBLE_EQ(m.boxplots[0].median, 55);
  EXPECT_EQ(m.boxplots[1].count, 0);
}

}  // namespace
}  // namespace bblib
