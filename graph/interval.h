// Closed intervals over the extended reals with outward rounding, for the consistency check of
// Bagel graphs (the interval analysis of c_bagel, after Moore's interval arithmetic). An
// Interval stands for a set of doubles: the finite values in [lo, hi], plus +-inf where an end is
// infinite and `infinite` is set, plus NaN when `nan` is set. Every operation returns a superset
// of the exact results (bounds rounded outward with error-free transformations, so exact
// operations such as x*1 or x+0 stay exact). Plain value, thread-compatible.
#pragma once

#include <string>

namespace bblib {

struct Interval {
  double lo = 0;
  double hi = 0;
  bool nan = false;       // NaN is a possible value
  bool infinite = false;  // an infinite end is attained (1/0), not just unbounded

  static Interval Point(double value);
  static Interval Of(double lo, double hi);  // requires lo <= hi
  // Any finite real: an input without a declared range.
  static Interval Entire();

  bool Contains(double value) const { return lo <= value && value <= hi; }
  bool Bounded() const;
  // "[0, 2]", "[-inf, inf] or inf", "... or NaN": numbers in shortest round-trip form.
  std::string ToString() const;
  bool operator==(const Interval&) const = default;
};

// The smallest interval holding both.
Interval Hull(const Interval& a, const Interval& b);
Interval Add(const Interval& a, const Interval& b);
Interval Mul(const Interval& a, const Interval& b);
// a / [d_lo, d_hi] with 0 < d_lo <= d_hi.
Interval DivPositive(const Interval& a, double d_lo, double d_hi);
// a^k for an integer k >= 1, exact for even k (x*x is never negative).
Interval IntPower(const Interval& a, int k);
// 1/a; an interval holding 0 gives [-inf, inf] with `infinite` set.
Interval Inverse(const Interval& a);
// sqrt over the part of a that is >= 0 ([0, 0] when there is none).
Interval SqrtNonNegative(const Interval& a);

// Bounds rounded outward by one unit in the last place (for results of libm functions).
double RoundDown(double value);
double RoundUp(double value);

// Correctly rounded arithmetic in one direction (up = towards +inf), from the exact error terms
// of Knuth's TwoSum and of fma (Muller et al., Handbook of Floating-Point Arithmetic, ch. 4).
// 0 * inf is 0 here: a bound product, where infinite bounds mean "unbounded".
double AddRounded(double a, double b, bool up);
double MulRounded(double a, double b, bool up);
double DivRounded(double a, double b, bool up);  // b != 0

}  // namespace bblib
