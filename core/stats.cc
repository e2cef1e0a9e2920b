#include "core/stats.h"

#include <algorithm>
#include <cmath>

namespace bblib {

double FeatureStats::Std() const {
  if (count == 0) return 0;
  return std::sqrt(std::max(0.0, m2 / static_cast<double>(count)));
}

double FeatureStats::MeanOfSquares() const {
  if (count == 0) return 0;
  return m2 / static_cast<double>(count) + mean * mean;
}

void FeatureStats::Add(double x) {
  ++count;
  double delta = x - mean;
  mean += delta / static_cast<double>(count);
  m2 += delta * (x - mean);
}

void FeatureStats::AddCycleStd(double s) {
  ++cycle_count;
  cycle_mean += (s - cycle_mean) / static_cast<double>(cycle_count);
}

FeatureStats FeatureStats::FromAggregate(std::int64_t n, double mean, double std,
                                         double cycle_std) {
  FeatureStats stats;
  if (n <= 0) return stats;
  stats.count = n;
  stats.mean = mean;
  stats.m2 = std * std * static_cast<double>(n);
  stats.cycle_count = n;
  stats.cycle_mean = cycle_std;
  return stats;
}

FeatureStats FeatureStats::Merge(const FeatureStats& a, const FeatureStats& b) {
  FeatureStats out;
  if (a.count == 0) {
    out.count = b.count;
    out.mean = b.mean;
    out.m2 = b.m2;
  } else if (b.count == 0) {
    out.count = a.count;
    out.mean = a.mean;
    out.m2 = a.m2;
  } else {
    out.count = a.count + b.count;
    double na = static_cast<double>(a.count);
    double nb = static_cast<double>(b.count);
    double n = static_cast<double>(out.count);
    double delta = b.mean - a.mean;
    out.mean = a.mean + delta * nb / n;
    out.m2 = a.m2 + b.m2 + delta * delta * na * nb / n;
  }
  out.cycle_count = a.cycle_count + b.cycle_count;
  if (a.cycle_count == 0) {
    out.cycle_mean = b.cycle_mean;
  } else if (b.cycle_count == 0) {
    out.cycle_mean = a.cycle_mean;
  } else {
    double ca = static_cast<double>(a.cycle_count);
    double cb = static_cast<double>(b.cycle_count);
    out.cycle_mean = a.cycle_mean + (b.cycle_mean - a.cycle_mean) * cb / (ca + cb);
  }
  return out;
}

EvaluationStats EvaluationStats::Merge(const EvaluationStats& a, const EvaluationStats& b) {
  EvaluationStats out;
  out.n = a.n + b.n;
  out.failures = a.failures + b.failures;
  out.features.resize(std::max(a.features.size(), b.features.size()));
  for (std::size_t i = 0; i < out.features.size(); ++i) {
    FeatureStats fa = i < a.features.size() ? a.features[i] : FeatureStats{};
    FeatureStats fb = i < b.features.size() ? b.features[i] : FeatureStats{};
    out.features[i] = FeatureStats::Merge(fa, fb);
  }
  return out;
}

}  // namespace bblib
