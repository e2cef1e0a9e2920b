// The transfer functions of Bagel's atomic node types (c_bagel's src/node_types/atomic.c), on
// values and on intervals. Ports are the node's merged input ports in order: ATAN2(y, x) =
// atan2(port 0, port 1), POW = port 0 ^ port 1, MOD = fmod(port 0, port 1), and the selectors
// `>0` / `==0` give port 1 when port 0 is > 0 / |port 0| < 1e-9, else port 2. Pure functions,
// thread-safe. INPUT, OUTPUT and PIPE pass port 0 through; SUBGRAPH is the evaluator's business.
#pragma once

#include <string>
#include <vector>

#include "graph/graph_plan.h"
#include "graph/interval.h"

namespace bblib {

// FSIGMOID(x) = 1 / (1 + exp(-4.924273 x)), the steepened sigmoid of NEAT (c_bagel).
inline constexpr double kSigmoidSlope = 4.924273;
// `==0` compares |x| < kZeroEpsilon (c_bagel's bg_EPSILON, taken as 1e-9 here).
inline constexpr double kZeroEpsilon = 1e-9;

// Requires ports.size() == NodeArity(kind) (the plan checks it); kind is not kSubgraph.
double ApplyNode(NodeKind kind, const std::vector<double>& ports);

enum class SingularityKind {
  kDivisionByZero,  // 1/x or fmod(x, y) with 0 possible, pow(0, negative)
  kDomain,          // sqrt below 0, asin/acos outside [-1, 1], negative base ^ fractional power
  kPole,            // tan at pi/2 + k pi
  kNaN,             // inf - inf, 0 * inf, sin(inf), ... from values that were not NaN
  kInfinity,        // overflow of finite values to +-inf
};
const char* SingularityKindName(SingularityKind kind);  // "division_by_zero", ...

struct SingularityNote {
  SingularityKind kind = SingularityKind::kNaN;
  std::string message;
};

// An enclosure of ApplyNode over the port intervals; each possible singularity is appended to
// `notes` (division by zero, domain, pole). NaN and overflow that arise without such a cause are
// found by the caller from the flags of the result.
Interval ApplyNodeInterval(NodeKind kind, const std::vector<Interval>& ports,
                           std::vector<SingularityNote>* notes);

}  // namespace bblib
