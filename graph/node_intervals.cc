// Interval enclosures of the node types (see node_functions.h).
#include "graph/node_functions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bblib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
const double kPiUp = std::nextafter(kPi, kInf);     // pi rounded up
const double kHalfPiUp = std::nextafter(kPi / 2, kInf);

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-kSigmoidSlope * x)); }

// Outward rounding of a libm result f(arg), except f(0) == 0, which is exact for the odd
// functions sin, tan, tanh, asin.
double Down(double arg, double value) { return arg == 0 && value == 0 ? 0 : RoundDown(value); }
double Up(double arg, double value) { return arg == 0 && value == 0 ? 0 : RoundUp(value); }

// A monotone libm function applied to the ends, rounded outward by one ulp and clamped to the
// function's range [range_lo, range_hi].
Interval Monotone(const Interval& x, double (*f)(double), bool increasing, double range_lo,
                  double range_hi) {
  Interval out = x;
  double a_arg = increasing ? x.lo : x.hi;
  double b_arg = increasing ? x.hi : x.lo;
  out.lo = std::clamp(Down(a_arg, f(a_arg)), range_lo, range_hi);
  out.hi = std::clamp(Up(b_arg, f(b_arg)), range_lo, range_hi);
  return out;
}

// True when offset + k * period lies in [lo, hi] for some integer k, with a margin that makes
// the answer err towards "yes" (the bound it sets is then only less tight).
bool HitsPeriodic(double lo, double hi, double offset, double period) {
  double margin = 1e-12 * std::max({1.0, std::fabs(lo), std::fabs(hi)});
  double k = std::floor((lo - offset) / period) - 1;
  for (int step = 0; step < 4; ++step, k += 1) {
    double point = offset + k * period;
    if (point >= lo - margin && point <= hi + margin) return true;
  }
  return false;
}

// sin or cos: exact extremes from the critical points inside the interval.
Interval Periodic(const Interval& x, bool is_sin) {
  Interval out = x;
  out.infinite = false;
  out.nan = x.nan || x.infinite;  // sin(+-inf) is NaN
  if (!x.Bounded() || x.hi - x.lo >= 2 * kPi) {
    out.lo = -1;
    out.hi = 1;
    return out;
  }
  double a = is_sin ? std::sin(x.lo) : std::cos(x.lo);
  double b = is_sin ? std::sin(x.hi) : std::cos(x.hi);
  double low_arg = a <= b ? x.lo : x.hi;
  double high_arg = a <= b ? x.hi : x.lo;
  out.lo = std::max(-1.0, Down(low_arg, std::min(a, b)));
  out.hi = std::min(1.0, Up(high_arg, std::max(a, b)));
  // Maxima of sin at pi/2 + 2k pi, minima at -pi/2 + 2k pi; cos: 2k pi and pi + 2k pi.
  double max_at = is_sin ? kPi / 2 : 0;
  double min_at = is_sin ? -kPi / 2 : kPi;
  if (HitsPeriodic(x.lo, x.hi, max_at, 2 * kPi)) out.hi = 1;
  if (HitsPeriodic(x.lo, x.hi, min_at, 2 * kPi)) out.lo = -1;
  return out;
}

void Note(std::vector<SingularityNote>* notes, SingularityKind kind, const std::string& message) {
  notes->push_back({kind, message});
}

Interval Atan2(const Interval& y, const Interval& x) {
  Interval out;
  out.nan = x.nan || y.nan;
  // On x > 0, y > 0 or y < 0 the function is monotone in each argument: extremes at corners.
  if (x.lo > 0 || y.lo > 0 || y.hi < 0) {
    out.lo = kInf;
    out.hi = -kInf;
    for (double yy : {y.lo, y.hi}) {
      for (double xx : {x.lo, x.hi}) {
        double v = std::atan2(yy, xx);
        out.lo = std::min(out.lo, v);
        out.hi = std::max(out.hi, v);
      }
    }
    out.lo = std::max(-kPiUp, RoundDown(out.lo));
    out.hi = std::min(kPiUp, RoundUp(out.hi));
    return out;
  }
  // The box touches the branch cut (x <= 0, y = 0) or the origin.
  out.lo = -kPiUp;
  out.hi = kPiUp;
  return out;
}

Interval Pow(const Interval& base, const Interval& exponent, std::vector<SingularityNote>* notes) {
  Interval out = Interval::Entire();
  out.nan = base.nan || exponent.nan;
  bool integer_point = exponent.lo == exponent.hi && std::isfinite(exponent.lo) &&
                       std::floor(exponent.lo) == exponent.lo;
  std::string where = "pow(x, y) with x in " + base.ToString() + ", y in " + exponent.ToString();
  // x^0 == 1 for every x, NaN included.
  if (integer_point && exponent.lo == 0) {
    Interval one = Interval::Point(1);
    one.nan = exponent.nan;
    return one;
  }
  bool zero_to_negative = base.Contains(0) && exponent.lo < 0;
  if (zero_to_negative) {
    Note(notes, SingularityKind::kDivisionByZero, where + ": 0 to a negative power");
    out.infinite = true;
  }
  if (base.lo < 0 && !integer_point) {
    Note(notes, SingularityKind::kDomain, where + ": negative base with a fractional exponent");
    out.nan = true;
    return out;
  }
  if (zero_to_negative) return out;
  // Integer exponent n on a base that may be negative: even powers are never negative, odd
  // powers and negative powers (base of one sign) are monotone on the interval.
  if (integer_point && base.lo < 0) {
    double n = exponent.lo;
    bool even = std::fmod(n, 2.0) == 0;
    double mig = base.Contains(0) ? 0 : std::min(std::fabs(base.lo), std::fabs(base.hi));
    double mag = std::max(std::fabs(base.lo), std::fabs(base.hi));
    if (even && n > 0) {
      out.lo = RoundDown(std::pow(mig, n));
      out.hi = RoundUp(std::pow(mag, n));
    } else {
      double a = std::pow(base.lo, n);
      double b = std::pow(base.hi, n);
      out.lo = RoundDown(std::min(a, b));
      out.hi = RoundUp(std::max(a, b));
      if (even) out.lo = std::max(out.lo, 0.0);
    }
  } else {
    // base >= 0: x^y is monotone in x for fixed y and in y for fixed x: extremes at corners.
    out.lo = kInf;
    out.hi = -kInf;
    for (double xx : {base.lo, base.hi}) {
      for (double yy : {exponent.lo, exponent.hi}) {
        double v = std::pow(xx, yy);
        out.lo = std::min(out.lo, v);
        out.hi = std::max(out.hi, v);
      }
    }
    out.lo = std::max(0.0, RoundDown(out.lo));
    out.hi = RoundUp(out.hi);
  }
  out.infinite = base.infinite || exponent.infinite || (base.Bounded() && exponent.Bounded() &&
                                                        !out.Bounded());
  return out;
}

Interval Mod(const Interval& a, const Interval& b, std::vector<SingularityNote>* notes) {
  Interval out = a;
  out.infinite = false;
  // fmod(x, 0) and fmod(+-inf, y) are NaN.
  out.nan = a.nan || b.nan || a.infinite;
  if (b.Contains(0)) {
    Note(notes, SingularityKind::kDivisionByZero,
         "fmod(x, y) with y in " + b.ToString() + " (contains 0)");
    out.nan = true;
  }
  double b_mag = std::max(std::fabs(b.lo), std::fabs(b.hi));
  double b_mig = b.Contains(0) ? 0 : std::min(std::fabs(b.lo), std::fabs(b.hi));
  double a_mag = std::max(std::fabs(a.lo), std::fabs(a.hi));
  if (a_mag < b_mig) return out;  // |x| < |y|: fmod(x, y) == x
  // fmod(x, y) has the sign of x and |fmod(x, y)| < |y|, <= |x|.
  out.lo = a.lo >= 0 ? 0 : -std::min(-a.lo, b_mag);
  out.hi = a.hi <= 0 ? 0 : std::min(a.hi, b_mag);
  return out;
}

// `>0` / `==0`: port 1 when the condition surely holds, port 2 when it surely fails, else both.
Interval Select(const Interval& condition, const Interval& when_true, const Interval& when_false,
                bool greater_than_zero) {
  bool always;
  bool never;
  if (greater_than_zero) {
    always = condition.lo > 0 && !condition.nan;  // NaN > 0 is false
    never = condition.hi <= 0;
  } else {
    always = condition.lo > -kZeroEpsilon && condition.hi < kZeroEpsilon && !condition.nan;
    never = condition.lo >= kZeroEpsilon || condition.hi <= -kZeroEpsilon;
  }
  if (always) return when_true;
  if (never) return when_false;
  return Hull(when_true, when_false);
}

}  // namespace

Interval ApplyNodeInterval(NodeKind kind, const std::vector<Interval>& p,
                           std::vector<SingularityNote>* notes) {
  switch (kind) {
    case NodeKind::kInput:
    case NodeKind::kOutput:
    case NodeKind::kPipe:
    case NodeKind::kSubgraph: return p.empty() ? Interval::Point(0) : p[0];
    case NodeKind::kDivide:
      if (p[0].Contains(0)) {
        Note(notes, SingularityKind::kDivisionByZero,
             "1/x with x in " + p[0].ToString() + " (contains 0)");
      }
      return Inverse(p[0]);
    case NodeKind::kSin: return Periodic(p[0], true);
    case NodeKind::kCos: return Periodic(p[0], false);
    case NodeKind::kTan: {
      Interval out = Monotone(p[0], [](double v) { return std::tan(v); }, true, -kInf, kInf);
      out.nan = p[0].nan || p[0].infinite;
      out.infinite = false;
      if (!p[0].Bounded() || p[0].hi - p[0].lo >= kPi ||
          HitsPeriodic(p[0].lo, p[0].hi, kPi / 2, kPi)) {
        Note(notes, SingularityKind::kPole,
             "tan(x) with x in " + p[0].ToString() + " (contains a pole pi/2 + k pi)");
        out.lo = -kInf;
        out.hi = kInf;
      }
      return out;
    }
    case NodeKind::kAsin:
    case NodeKind::kAcos: {
      const bool is_asin = kind == NodeKind::kAsin;
      Interval x = p[0];
      if (x.lo < -1 || x.hi > 1) {
        Note(notes, SingularityKind::kDomain,
             std::string(is_asin ? "asin" : "acos") + "(x) with x in " + x.ToString() +
                 " (outside [-1, 1])");
        x.nan = true;
      }
      x.infinite = false;
      // The part inside the domain; none at all gives the function's whole range.
      double lo = std::max(x.lo, -1.0);
      double hi = std::min(x.hi, 1.0);
      if (lo > hi) {
        lo = -1;
        hi = 1;
      }
      Interval inside = x;
      inside.lo = lo;
      inside.hi = hi;
      return is_asin ? Monotone(inside, [](double v) { return std::asin(v); }, true, -kHalfPiUp, kHalfPiUp)
                     : Monotone(inside, [](double v) { return std::acos(v); }, false, 0, kPiUp);
    }
    case NodeKind::kTanh: {
      Interval out = Monotone(p[0], [](double v) { return std::tanh(v); }, true, -1, 1);
      out.infinite = false;
      return out;
    }
    case NodeKind::kAbs: {
      Interval out = p[0];
      if (p[0].lo >= 0) return out;
      if (p[0].hi <= 0) {
        out.lo = -p[0].hi;
        out.hi = -p[0].lo;
        return out;
      }
      out.lo = 0;
      out.hi = std::max(-p[0].lo, p[0].hi);
      return out;
    }
    case NodeKind::kSqrt: {
      Interval out = SqrtNonNegative(p[0]);
      if (p[0].lo < 0) {
        Note(notes, SingularityKind::kDomain,
             "sqrt(x) with x in " + p[0].ToString() + " (below 0)");
        out.nan = true;
      }
      return out;
    }
    case NodeKind::kFsigmoid: {
      Interval out = Monotone(p[0], Sigmoid, true, 0, 1);
      out.infinite = false;
      return out;
    }
    case NodeKind::kAtan2: return Atan2(p[0], p[1]);
    case NodeKind::kPow: return Pow(p[0], p[1], notes);
    case NodeKind::kMod: return Mod(p[0], p[1], notes);
    case NodeKind::kGreaterThanZero: return Select(p[0], p[1], p[2], true);
    case NodeKind::kEqualToZero: return Select(p[0], p[1], p[2], false);
  }
  return Interval::Entire();
}

}  // namespace bblib
