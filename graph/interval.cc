#include "graph/interval.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace bblib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Format(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

// The rounded value `s` of an exact result s + err, moved one step in the direction `up` when
// the error says the exact result lies that way.
double Adjust(double s, double err, bool up) {
  if (up && err > 0) return std::nextafter(s, kInf);
  if (!up && err < 0) return std::nextafter(s, -kInf);
  return s;
}

// An overflow of finite operands: the exact result is finite, beyond DBL_MAX.
double Overflowed(double s, bool up) {
  if (s > 0) return up ? kInf : DBL_MAX;
  return up ? -DBL_MAX : -kInf;
}

// Below this magnitude a product or quotient may be inexact without a representable error term
// (underflow); the result is then widened by one step each way.
constexpr double kTiny = 0x1p-960;

}  // namespace

Interval Interval::Point(double value) { return {value, value, false, false}; }
Interval Interval::Of(double low, double high) { return {low, high, false, false}; }
Interval Interval::Entire() { return {-kInf, kInf, false, false}; }

bool Interval::Bounded() const { return std::isfinite(lo) && std::isfinite(hi); }

std::string Interval::ToString() const {
  std::string out = "[" + Format(lo) + ", " + Format(hi) + "]";
  if (infinite) out += " or inf";
  if (nan) out += " or NaN";
  return out;
}

double RoundDown(double value) {
  return std::isfinite(value) ? std::nextafter(value, -kInf) : value;
}
double RoundUp(double value) { return std::isfinite(value) ? std::nextafter(value, kInf) : value; }

double AddRounded(double a, double b, bool up) {
  double s = a + b;
  if (std::isnan(s)) return up ? kInf : -kInf;  // inf - inf: the caller flags NaN
  if (std::isinf(s)) return std::isfinite(a) && std::isfinite(b) ? Overflowed(s, up) : s;
  // TwoSum: a + b == s + err exactly.
  double b_virtual = s - a;
  double err = (a - (s - b_virtual)) + (b - b_virtual);
  return Adjust(s, err, up);
}

double MulRounded(double a, double b, bool up) {
  if (a == 0 || b == 0) return 0;
  double p = a * b;
  if (std::isinf(p)) return std::isfinite(a) && std::isfinite(b) ? Overflowed(p, up) : p;
  if (std::fabs(p) < kTiny) return up ? std::nextafter(p, kInf) : std::nextafter(p, -kInf);
  // a * b == p + fma(a, b, -p) exactly.
  return Adjust(p, std::fma(a, b, -p), up);
}

double DivRounded(double a, double b, bool up) {
  if (a == 0) return 0;
  double q = a / b;
  if (std::isinf(q)) return std::isfinite(a) ? Overflowed(q, up) : q;
  if (std::isinf(b)) return 0;  // finite / inf
  if (std::fabs(q) < kTiny) return up ? std::nextafter(q, kInf) : std::nextafter(q, -kInf);
  // a / b == q + r / b with r = a - q*b exact (fma).
  double r = std::fma(-q, b, a);
  double err = (r == 0) ? 0 : ((r > 0) == (b > 0) ? 1.0 : -1.0);
  return Adjust(q, err, up);
}

Interval Hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.nan || b.nan, a.infinite || b.infinite};
}

Interval Add(const Interval& a, const Interval& b) {
  Interval out;
  out.lo = AddRounded(a.lo, b.lo, false);
  out.hi = AddRounded(a.hi, b.hi, true);
  // inf + (-inf) is NaN: possible when both infinities are attained.
  bool opposite = (a.infinite && b.infinite) &&
                  ((a.hi == kInf && b.lo == -kInf) || (a.lo == -kInf && b.hi == kInf));
  out.nan = a.nan || b.nan || opposite;
  bool overflow = a.Bounded() && b.Bounded() && !out.Bounded();
  out.infinite = a.infinite || b.infinite || overflow;
  return out;
}

Interval Mul(const Interval& a, const Interval& b) {
  Interval out;
  const double corners[4][2] = {{a.lo, b.lo}, {a.lo, b.hi}, {a.hi, b.lo}, {a.hi, b.hi}};
  out.lo = kInf;
  out.hi = -kInf;
  for (const auto& c : corners) {
    out.lo = std::min(out.lo, MulRounded(c[0], c[1], false));
    out.hi = std::max(out.hi, MulRounded(c[0], c[1], true));
  }
  // 0 * inf is NaN when an infinity is attained and 0 is possible on the other side.
  out.nan = a.nan || b.nan || (a.infinite && b.Contains(0)) || (b.infinite && a.Contains(0));
  bool overflow = a.Bounded() && b.Bounded() && !out.Bounded();
  // inf * 0 is NaN, not inf: an infinity times the point 0 never stays infinite.
  bool a_zero = a.lo == 0 && a.hi == 0;
  bool b_zero = b.lo == 0 && b.hi == 0;
  out.infinite = (a.infinite && !b_zero) || (b.infinite && !a_zero) || overflow;
  return out;
}

Interval DivPositive(const Interval& a, double d_lo, double d_hi) {
  Interval out = a;
  out.lo = std::min(DivRounded(a.lo, d_lo, false), DivRounded(a.lo, d_hi, false));
  out.hi = std::max(DivRounded(a.hi, d_lo, true), DivRounded(a.hi, d_hi, true));
  return out;
}

Interval IntPower(const Interval& a, int k) {
  if (k == 1) return a;
  // |x|^k by repeated multiplication, rounded in one direction (monotone for x >= 0).
  auto magnitude_power = [k](double m, bool up) {
    double p = 1;
    for (int i = 0; i < k; ++i) p = MulRounded(p, m, up);
    return p;
  };
  Interval out = a;
  if (k % 2 == 0) {
    double mig = a.Contains(0) ? 0 : std::min(std::fabs(a.lo), std::fabs(a.hi));
    double mag = std::max(std::fabs(a.lo), std::fabs(a.hi));
    out.lo = magnitude_power(mig, false);
    out.hi = magnitude_power(mag, true);
  } else {
    out.lo = a.lo < 0 ? -magnitude_power(-a.lo, true) : magnitude_power(a.lo, false);
    out.hi = a.hi < 0 ? -magnitude_power(-a.hi, false) : magnitude_power(a.hi, true);
  }
  out.infinite = a.infinite || (a.Bounded() && !out.Bounded());
  return out;
}

Interval Inverse(const Interval& a) {
  Interval out = a;
  if (a.Contains(0)) {
    out.lo = -kInf;
    out.hi = kInf;
    out.infinite = true;
    return out;
  }
  out.lo = DivRounded(1, a.hi, false);
  out.hi = DivRounded(1, a.lo, true);
  out.infinite = !out.Bounded();
  return out;
}

Interval SqrtNonNegative(const Interval& a) {
  Interval out = a;
  double lo = std::max(a.lo, 0.0);
  double hi = std::max(a.hi, 0.0);
  // sqrt is correctly rounded; r*r vs x tells the direction of the error.
  auto rounded = [](double x, bool up) {
    double r = std::sqrt(x);
    if (!std::isfinite(r) || r == 0) return r;
    return Adjust(r, std::fma(-r, r, x), up);  // x == r*r + fma(-r, r, x) exactly
  };
  out.lo = rounded(lo, false);
  out.hi = rounded(hi, true);
  out.infinite = a.infinite && a.hi == kInf;
  return out;
}

}  // namespace bblib
