#include "graph/merge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace bblib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Median of a non-empty list: the middle value, or the mean of the two middle values.
double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  std::size_t n = values.size();
  if (n % 2 == 1) return values[n / 2];
  return (values[n / 2 - 1] + values[n / 2]) / 2;
}

// The same for bounds, rounded in one direction (the median is monotone in every argument).
double MedianRounded(std::vector<double> values, bool up) {
  std::sort(values.begin(), values.end());
  std::size_t n = values.size();
  if (n % 2 == 1) return values[n / 2];
  double sum = AddRounded(values[n / 2 - 1], values[n / 2], up);
  return std::isinf(sum) ? sum : sum / 2;  // halving is exact above the subnormal range
}

// Weight sums per source, as intervals: sum_j w_j over the edges of one source.
struct SourceTerm {
  Interval value;
  Interval weight_sum = Interval::Point(0);
  Interval weight_product = Interval::Point(1);
  int count = 0;
};

std::map<std::int64_t, SourceTerm> GroupBySource(const std::vector<WeightedInterval>& in) {
  std::map<std::int64_t, SourceTerm> groups;
  for (const auto& edge : in) {
    SourceTerm& term = groups[edge.source];
    term.value = edge.value;
    term.weight_sum = Add(term.weight_sum, Interval::Point(edge.weight));
    term.weight_product = Mul(term.weight_product, Interval::Point(edge.weight));
    ++term.count;
  }
  return groups;
}

// sum_i w_i * v_i with edges of one source grouped: (sum_j w_j) * v.
Interval LinearSum(const std::vector<WeightedInterval>& in) {
  Interval sum = Interval::Point(0);
  for (const auto& [source, term] : GroupBySource(in)) {
    sum = Add(sum, Mul(term.value, term.weight_sum));
  }
  return sum;
}

Interval Scaled(const WeightedInterval& edge) {
  return Mul(edge.value, Interval::Point(edge.weight));
}

}  // namespace

double MergeValues(MergeType merge, double bias, double d, const std::vector<WeightedValue>& in) {
  const std::size_t n = in.size();
  switch (merge) {
    // SUM: b + sum_i w_i v_i; b + d when n = 0.
    case MergeType::kSum: {
      double value = bias;
      if (n == 0) return value + d;
      for (const auto& e : in) value += e.value * e.weight;
      return value;
    }
    // WEIGHTED_SUM: (sum_i w_i v_i) / (sum_i |w_i|) + b; d / 1 + b when n = 0; b alone when
    // sum_i |w_i| <= 1e-9.
    case MergeType::kWeightedSum: {
      double value = 0;
      double weights = 0;
      if (n == 0) {
        value = d;
        weights = 1;
      }
      for (const auto& e : in) {
        value += e.value * e.weight;
        weights += std::fabs(e.weight);
      }
      return weights > kWeightEpsilon ? value / weights + bias : bias;
    }
    // PRODUCT: b * prod_i (w_i v_i); b * d when n = 0.
    case MergeType::kProduct: {
      double value = bias;
      if (n == 0) return value * d;
      for (const auto& e : in) value *= e.value * e.weight;
      return value;
    }
    // MIN: min(b, min_i w_i v_i); min(b, d) when n = 0. NaN values lose every comparison.
    // MAX: the same with max. The bias takes part as a candidate, as in c_bagel.
    case MergeType::kMin:
    case MergeType::kMax: {
      const bool is_min = merge == MergeType::kMin;
      double value = bias;
      auto take = [&](double v) {
        if (is_min ? v < value : v > value) value = v;
      };
      if (n == 0) take(d);
      for (const auto& e : in) take(e.value * e.weight);
      return value;
    }
    // MEDIAN: median_i(w_i v_i) + b (mean of the two middle values for even n); d + b when n = 0.
    case MergeType::kMedian: {
      if (n == 0) return d + bias;
      std::vector<double> values;
      for (const auto& e : in) values.push_back(e.value * e.weight);
      return Median(values) + bias;
    }
    // MEAN: (sum_i w_i v_i) / n + b; d + b when n = 0.
    case MergeType::kMean: {
      if (n == 0) return d + bias;
      double value = 0;
      for (const auto& e : in) value += e.value * e.weight;
      return value / static_cast<double>(n) + bias;
    }
    // NORM: sqrt(b^2 + sum_i (w_i v_i)^2); sqrt(b^2 + d^2) when n = 0.
    case MergeType::kNorm: {
      double value = bias * bias;
      if (n == 0) value += d * d;
      for (const auto& e : in) value += (e.value * e.weight) * (e.value * e.weight);
      return std::sqrt(value);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

Interval MergeIntervals(MergeType merge, double bias, const Interval& d,
                        const std::vector<WeightedInterval>& in) {
  const Interval b = Interval::Point(bias);
  const std::size_t n = in.size();
  switch (merge) {
    case MergeType::kSum:
      return n == 0 ? Add(b, d) : Add(b, LinearSum(in));
    case MergeType::kWeightedSum: {
      if (n == 0) return Add(d, b);
      double weights_lo = 0;
      double weights_hi = 0;
      for (const auto& e : in) {
        weights_lo = AddRounded(weights_lo, std::fabs(e.weight), false);
        weights_hi = AddRounded(weights_hi, std::fabs(e.weight), true);
      }
      if (weights_hi <= kWeightEpsilon) return b;
      Interval quotient = DivPositive(LinearSum(in), weights_lo, weights_hi);
      // Near the threshold both branches are possible.
      if (weights_lo <= kWeightEpsilon) quotient = Hull(quotient, Interval::Point(0));
      return Add(quotient, b);
    }
    case MergeType::kProduct: {
      if (n == 0) return Mul(b, d);
      Interval value = b;
      for (const auto& [source, term] : GroupBySource(in)) {
        value = Mul(value, Mul(IntPower(term.value, term.count), term.weight_product));
      }
      return value;
    }
    case MergeType::kMin:
    case MergeType::kMax: {
      const bool is_min = merge == MergeType::kMin;
      std::vector<Interval> terms;
      if (n == 0) terms.push_back(d);
      for (const auto& e : in) terms.push_back(Scaled(e));
      // The result is the bias or one of the values that are not NaN: the lower end (for MIN)
      // is the least lower end; the upper end only counts values that are never NaN.
      Interval out = b;
      for (const auto& t : terms) {
        out.infinite = out.infinite || t.infinite;
        if (is_min) {
          out.lo = std::min(out.lo, t.lo);
          if (!t.nan) out.hi = std::min(out.hi, t.hi);
        } else {
          out.hi = std::max(out.hi, t.hi);
          if (!t.nan) out.lo = std::max(out.lo, t.lo);
        }
      }
      return out;
    }
    case MergeType::kMedian: {
      if (n == 0) return Add(d, b);
      std::vector<double> lows;
      std::vector<double> highs;
      Interval hull = Scaled(in[0]);
      for (const auto& e : in) {
        Interval t = Scaled(e);
        lows.push_back(t.lo);
        highs.push_back(t.hi);
        hull = Hull(hull, t);
      }
      Interval median = hull;  // with NaN among the values the order is undefined: the hull
      if (!hull.nan) {
        median.lo = MedianRounded(lows, false);
        median.hi = MedianRounded(highs, true);
        bool opposite = hull.infinite && hull.lo == -kInf && hull.hi == kInf && n % 2 == 0;
        median.nan = opposite;  // (-inf + inf) / 2
      }
      return Add(median, b);
    }
    case MergeType::kMean: {
      if (n == 0) return Add(d, b);
      double count = static_cast<double>(n);
      return Add(DivPositive(LinearSum(in), count, count), b);
    }
    case MergeType::kNorm: {
      Interval value = IntPower(b, 2);
      if (n == 0) value = Add(value, IntPower(d, 2));
      for (const auto& e : in) value = Add(value, IntPower(Scaled(e), 2));
      return SqrtNonNegative(value);
    }
  }
  return Interval::Entire();
}

}  // namespace bblib
