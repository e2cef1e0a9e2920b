#include "core/query_request.h"

namespace bblib {

const char* MissingPolicyName(MissingPolicy policy) {
  return policy == MissingPolicy::kSafe ? "safe" : "curious";
}

const char* BallparkMethodName(BallparkMethod method) {
  switch (method) {
    case BallparkMethod::kBest: return "best";
    case BallparkMethod::kRandom: return "random";
    case BallparkMethod::kWeighted: return "weighted";
    case BallparkMethod::kAverage: return "average";
  }
  return "best";
}

}  // namespace bblib
