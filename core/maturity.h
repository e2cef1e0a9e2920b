// Maturity statistics of a case base (SPEC section 6), computed from its evaluations: per state
// feature a histogram over its bins, per performance feature a box plot of the evaluation means,
// and context coverage per feature and jointly. Pure functions, thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/evaluation.h"
#include "core/schema.h"

namespace bblib {

struct BinHistogram {
  std::string feature;
  std::string unit;
  std::vector<double> centers;             // bin centers, one per bin (N + 1)
  std::vector<std::int64_t> experiences;   // contributions (sum of evaluation n) per bin
  std::vector<std::int64_t> evaluations;   // evaluations per bin
  std::int64_t lacking = 0;                // evaluations whose context lacks the feature
};

// Tukey box plot of the evaluation means of one feature. Quartiles interpolate linearly between
// order statistics (q = x[floor(h)] + (h - floor(h)) (x[floor(h)+1] - x[floor(h)]),
// h = (n - 1) p; Hyndman & Fan type 7); whiskers end at the most extreme means within
// 1.5 IQR of the quartiles, outliers lie beyond.
struct BoxPlot {
  std::string feature;
  std::string unit;
  PerformanceKind kind = PerformanceKind::kAction;
  std::int64_t count = 0;  // evaluations that have the feature
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
  double whisker_low = 0, whisker_high = 0;
  std::vector<double> outliers;  // sorted
};

struct FeatureCoverage {
  std::string feature;
  std::int64_t visited = 0;  // bins with at least one evaluation
  std::int64_t bins = 0;     // N + 1
};

struct Coverage {
  std::vector<FeatureCoverage> features;
  std::int64_t visited_contexts = 0;  // distinct full contexts (contexts lacking a feature excluded)
  double joint_bins = 0;              // product of the features' bin counts
  double joint_ratio() const {
    return joint_bins > 0 ? static_cast<double>(visited_contexts) / joint_bins : 0;
  }
};

struct Maturity {
  std::vector<BinHistogram> histograms;
  std::vector<BoxPlot> boxplots;
  Coverage coverage;
};

// Quantile p in [0, 1] of sorted values (type 7). Requires a non-empty input.
double Quantile(const std::vector<double>& sorted, double p);
BoxPlot ComputeBoxPlot(const PerformanceFeature& feature, std::vector<double> values);
Maturity ComputeMaturity(const Schema& schema, const std::vector<EvaluationRecord>& evaluations);

}  // namespace bblib
