#include "graph/node_functions.h"

#include <cmath>
#include <limits>

namespace bblib {
namespace {

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-kSigmoidSlope * x)); }

}  // namespace

const char* SingularityKindName(SingularityKind kind) {
  switch (kind) {
    case SingularityKind::kDivisionByZero: return "division_by_zero";
    case SingularityKind::kDomain: return "domain";
    case SingularityKind::kPole: return "pole";
    case SingularityKind::kNaN: return "nan";
    case SingularityKind::kInfinity: return "infinity";
  }
  return "unknown";
}

double ApplyNode(NodeKind kind, const std::vector<double>& p) {
  switch (kind) {
    case NodeKind::kInput:
    case NodeKind::kOutput:
    case NodeKind::kPipe:
    case NodeKind::kSubgraph: return p.empty() ? 0 : p[0];
    case NodeKind::kDivide: return 1.0 / p[0];
    case NodeKind::kSin: return std::sin(p[0]);
    case NodeKind::kAsin: return std::asin(p[0]);
    case NodeKind::kCos: return std::cos(p[0]);
    case NodeKind::kTan: return std::tan(p[0]);
    case NodeKind::kAcos: return std::acos(p[0]);
    case NodeKind::kTanh: return std::tanh(p[0]);
    case NodeKind::kAbs: return std::fabs(p[0]);
    case NodeKind::kSqrt: return std::sqrt(p[0]);
    case NodeKind::kFsigmoid: return Sigmoid(p[0]);
    case NodeKind::kAtan2: return std::atan2(p[0], p[1]);
    case NodeKind::kPow: return std::pow(p[0], p[1]);
    case NodeKind::kMod: return std::fmod(p[0], p[1]);
    case NodeKind::kGreaterThanZero: return p[0] > 0 ? p[1] : p[2];
    case NodeKind::kEqualToZero: return std::fabs(p[0]) < kZeroEpsilon ? p[1] : p[2];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace bblib
