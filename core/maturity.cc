#include "core/maturity.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/check.h"

namespace bblib {

double Quantile(const std::vector<double>& sorted, double p) {
  BBLIB_CHECK(!sorted.empty());
  double h = static_cast<double>(sorted.size() - 1) * p;
  auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

BoxPlot ComputeBoxPlot(const PerformanceFeature& feature, std::vector<double> values) {
  BoxPlot box;
  box.feature = feature.name;
  box.unit = feature.unit;
  box.kind = feature.kind;
  box.count = static_cast<std::int64_t>(values.size());
  if (values.empty()) return box;
  std::sort(values.begin(), values.end());
  box.min = values.front();
  box.max = values.back();
  box.q1 = Quantile(values, 0.25);
  box.median = Quantile(values, 0.5);
  box.q3 = Quantile(values, 0.75);
  double iqr = box.q3 - box.q1;
  double low_fence = box.q1 - 1.5 * iqr;
  double high_fence = box.q3 + 1.5 * iqr;
  box.whisker_low = box.q1;
  box.whisker_high = box.q3;
  for (double v : values) {
    if (v < low_fence || v > high_fence) {
      box.outliers.push_back(v);
    } else {
      box.whisker_low = std::min(box.whisker_low, v);
      box.whisker_high = std::max(box.whisker_high, v);
    }
  }
  return box;
}

Maturity ComputeMaturity(const Schema& schema, const std::vector<EvaluationRecord>& evaluations) {
  Maturity out;
  std::size_t ns = schema.state.size();
  // Histograms over every bin of every state feature.
  for (const auto& f : schema.state) {
    BinHistogram h;
    h.feature = f.name;
    h.unit = f.unit;
    auto bins = static_cast<std::size_t>(f.MaxBin() + 1);
    for (std::size_t b = 0; b < bins; ++b) h.centers.push_back(f.BinCenter(static_cast<int>(b)));
    h.experiences.assign(bins, 0);
    h.evaluations.assign(bins, 0);
    out.histograms.push_back(std::move(h));
  }
  std::set<std::vector<int>> full_contexts;
  for (const auto& e : evaluations) {
    bool full = true;
    for (std::size_t i = 0; i < ns; ++i) {
      auto& h = out.histograms[i];
      if (!e.context.Has(i) || static_cast<std::size_t>(e.context.bins[i]) >= h.centers.size()) {
        ++h.lacking;
        full = false;
        continue;
      }
      auto bin = static_cast<std::size_t>(e.context.bins[i]);
      h.experiences[bin] += e.stats.n;
      h.evaluations[bin] += 1;
    }
    if (full) full_contexts.insert(e.context.bins);
  }
  // Box plots of the evaluation means, one value per evaluation that has the feature.
  for (std::size_t j = 0; j < schema.performance.size(); ++j) {
    std::vector<double> means;
    for (const auto& e : evaluations) {
      if (j < e.stats.features.size() && e.stats.features[j].count > 0) {
        means.push_back(e.stats.features[j].mean);
      }
    }
    out.boxplots.push_back(ComputeBoxPlot(schema.performance[j], std::move(means)));
  }
  // Coverage: visited bins per feature, distinct full contexts against all bin combinations.
  out.coverage.joint_bins = 1;
  for (const auto& h : out.histograms) {
    FeatureCoverage c;
    c.feature = h.feature;
    c.bins = static_cast<std::int64_t>(h.centers.size());
    for (auto count : h.evaluations) c.visited += count > 0 ? 1 : 0;
    out.coverage.joint_bins *= static_cast<double>(c.bins);
    out.coverage.features.push_back(c);
  }
  out.coverage.visited_contexts = static_cast<std::int64_t>(full_contexts.size());
  return out;
}

}  // namespace bblib
