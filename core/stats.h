// Running statistics of one performance feature in one evaluation (SPEC section 2): count,
// mean and Welford's m2 of the cycle means, and the mean of the within-cycle std with its own
// count. Incremental update (Welford) and exact pooling (Chan et al.). Plain value.
#pragma once

#include <cstdint>
#include <vector>

namespace bblib {

struct FeatureStats {
  std::int64_t count = 0;        // contributions that gave this feature
  double mean = 0;               // mean of the cycle means
  double m2 = 0;                 // sum of squared deviations from the mean
  std::int64_t cycle_count = 0;  // contributions that gave a cycle std
  double cycle_mean = 0;         // mean of the cycle stds

  bool empty() const { return count == 0; }
  // Population std over contributions: sqrt(m2 / n).
  double Std() const;
  // The paper's mean of squares: m2 / n + mean^2.
  double MeanOfSquares() const;

  // Welford: delta = x - mean; mean += delta / n; m2 += delta * (x - mean).
  void Add(double x);
  // Running mean of the cycle std: cycle_mean += (s - cycle_mean) / cycle_count.
  void AddCycleStd(double s);

  // An aggregate of `n` values with population std `std` (m2 = std^2 * n) and mean cycle std.
  static FeatureStats FromAggregate(std::int64_t n, double mean, double std, double cycle_std);

  // Chan et al. (1979): n = na + nb, delta = mb - ma, mean = ma + delta * nb / n,
  // m2 = m2a + m2b + delta^2 * na * nb / n; the cycle std is pooled by its own counts.
  static FeatureStats Merge(const FeatureStats& a, const FeatureStats& b);

  bool operator==(const FeatureStats&) const = default;
};

// The statistics of one evaluation: n contributions (experiences count 1, aggregates their
// count), failures among them, and per performance feature (schema order) its FeatureStats.
struct EvaluationStats {
  std::int64_t n = 0;
  std::int64_t failures = 0;
  std::vector<FeatureStats> features;

  static EvaluationStats Merge(const EvaluationStats& a, const EvaluationStats& b);
  bool operator==(const EvaluationStats&) const = default;
};

}  // namespace bblib
