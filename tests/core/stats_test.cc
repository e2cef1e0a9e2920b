#include "core/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace bblib {
namespace {

// Two-pass reference: mean, then the sum of squared deviations.
void TwoPass(const std::vector<double>& xs, double* mean, double* m2) {
  long double sum = 0;
  for (double x : xs) sum += x;
  long double m = sum / static_cast<long double>(xs.size());
  long double sq = 0;
  for (double x : xs) sq += (x - m) * (x - m);
  *mean = static_cast<double>(m);
  *m2 = static_cast<double>(sq);
}

std::vector<double> RandomValues(std::mt19937_64& rng, int n, double center) {
  std::normal_distribution<double> dist(center, 3.0);
  std::vector<double> xs(static_cast<std::size_t>(n));
  for (auto& x : xs) x = dist(rng);
  return xs;
}

FeatureStats Incremental(const std::vector<double>& xs) {
  FeatureStats s;
  for (double x : xs) s.Add(x);
  return s;
}

TEST(FeatureStatsTest, IncrementalEqualsTwoPass) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    auto xs = RandomValues(rng, 1 + trial * 7, 1e4);  // large mean: where mean-of-squares fails
    double mean, m2;
    TwoPass(xs, &mean, &m2);
    FeatureStats s = Incremental(xs);
    EXPECT_EQ(s.count, static_cast<std::int64_t>(xs.size()));
    EXPECT_NEAR(s.mean, mean, 1e-9 * std::abs(mean));
    EXPECT_NEAR(s.m2, m2, 1e-7 * (1 + m2));
  }
}

TEST(FeatureStatsTest, MergeEqualsBatchAndIsCommutativeAndAssociative) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    auto a = RandomValues(rng, 1 + trial, 50);
    auto b = RandomValues(rng, 3 + 2 * trial, 60);
    auto c = RandomValues(rng, 5, 40);
    std::vector<double> all = a;
    all.insert(all.end(), b.begin(), b.end());
    all.insert(all.end(), c.begin(), c.end());
    double mean, m2;
    TwoPass(all, &mean, &m2);
    FeatureStats sa = Incremental(a), sb = Incremental(b), sc = Incremental(c);
    FeatureStats left = FeatureStats::Merge(FeatureStats::Merge(sa, sb), sc);
    FeatureStats right = FeatureStats::Merge(sa, FeatureStats::Merge(sb, sc));
    FeatureStats swapped = FeatureStats::Merge(sc, FeatureStats::Merge(sb, sa));
    for (const auto& s : {left, right, swapped}) {
      EXPECT_EQ(s.count, static_cast<std::int64_t>(all.size()));
      EXPECT_NEAR(s.mean, mean, 1e-12 * (1 + std::abs(mean)));
      EXPECT_NEAR(s.m2, m2, 1e-9 * (1 + m2));
    }
  }
}

TEST(FeatureStatsTest, EmptySideLeavesTheOtherAsIs) {
  FeatureStats s = Incremental({1, 2, 3});
  s.AddCycleStd(0.5);
  EXPECT_EQ(FeatureStats::Merge(s, FeatureStats{}), s);
  EXPECT_EQ(FeatureStats::Merge(FeatureStats{}, s), s);
}

TEST(FeatureStatsTest, AggregateFromStdOverCount) {
  // The paper's example: 53 evaluations, velocity x [45, 3]: m2 = 3^2 * 53.
  FeatureStats s = FeatureStats::FromAggregate(53, 45, 3, 0);
  EXPECT_DOUBLE_EQ(s.m2, 477);
  EXPECT_DOUBLE_EQ(s.Std(), 3);
  EXPECT_DOUBLE_EQ(s.MeanOfSquares(), 9 + 45 * 45);
}

TEST(FeatureStatsTest, CycleStdPoolsByItsOwnCount) {
  FeatureStats a;
  a.Add(1);
  a.AddCycleStd(2);
  FeatureStats b;
  b.Add(3);  // no cycle std given
  FeatureStats c;
  c.Add(5);
  c.AddCycleStd(4);
  FeatureStats m = FeatureStats::Merge(FeatureStats::Merge(a, b), c);
  EXPECT_EQ(m.count, 3);
  EXPECT_EQ(m.cycle_count, 2);
  EXPECT_DOUBLE_EQ(m.cycle_mean, 3);
  EXPECT_DOUBLE_EQ(m.mean, 3);
}

TEST(EvaluationStatsTest, MergeAddsCountsAndFailures) {
  EvaluationStats a{3, 1, {Incremental({1, 2, 3}), FeatureStats{}}};
  EvaluationStats b{2, 0, {Incremental({4, 5}), Incremental({7, 9})}};
  EvaluationStats m = EvaluationStats::Merge(a, b);
  EXPECT_EQ(m.n, 5);
  EXPECT_EQ(m.failures, 1);
  EXPECT_DOUBLE_EQ(m.features[0].mean, 3);
  EXPECT_DOUBLE_EQ(m.features[0].m2, 10);
  EXPECT_EQ(m.features[1].count, 2);  // the feature a lacked keeps b's statistics
  EXPECT_DOUBLE_EQ(m.features[1].mean, 8);
}

}  // namespace
}  // namespace bblib
