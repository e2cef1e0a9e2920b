// The merge of the values arriving at one input port, following c_bagel's
// src/merge_types.c (the formulas are in merge.cc and docs/graphs.md). n is the number of edges
// into the port, v_i the value an edge carries and w_i its weight, b the port's bias and d its
// default, used when no edge arrives. Pure functions, thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "core/graph.h"
#include "graph/interval.h"

namespace bblib {

struct WeightedValue {
  double value = 0;
  double weight = 1;
};

// The port's value for one evaluation step.
double MergeValues(MergeType merge, double bias, double default_value,
                   const std::vector<WeightedValue>& in);

struct WeightedInterval {
  Interval value;
  double weight = 1;
  // Edges with the same source (node output and step) carry the same value: SUM, WEIGHTED_SUM
  // and MEAN add their weights and PRODUCT takes powers, so x*x is never negative.
  std::int64_t source = 0;
};

// An enclosure of MergeValues over every choice of values in the intervals; the default is an
// interval too (INPUT nodes merge their range as their default).
Interval MergeIntervals(MergeType merge, double bias, const Interval& default_value,
                        const std::vector<WeightedInterval>& in);

// c_bagel's threshold below which WEIGHTED_SUM's sum of |weights| counts as zero.
inline constexpr double kWeightEpsilon = 1e-9;

}  // namespace bblib
