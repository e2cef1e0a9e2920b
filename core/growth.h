// Growth of a library over time (SPEC section 6): from the contributions' commit times, how many
// contexts and evaluations the library knew after each contribution. Pure function.
#pragma once

#include <cstdint>
#include <vector>

#include "core/library.h"

namespace bblib {

struct GrowthPoint {
  std::int64_t committed_at_ms = 0;
  std::int64_t contributions = 0;  // experiences + imported evaluations so far
  std::int64_t experiences = 0;    // step cycles so far (imported aggregates count their n)
  std::int64_t contexts = 0;       // distinct contexts so far
  std::int64_t evaluations = 0;    // distinct (configuration, context, setup) so far
};

// Contributions in commit order (ties: experiences by id, then aggregates by digest), sampled
// to at most `max_points` points (the last contribution always included).
std::vector<GrowthPoint> ComputeGrowth(const CaseBaseContent& content, std::size_t max_points);

}  // namespace bblib
