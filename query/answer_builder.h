// Steps 6-9 of SPEC section 4 on the exactly evaluated configurations: ranking, criticism's
// rejected list, k-NN, the ballpark choice (seeded draws, docs/query.md), predicted performance
// and the per-feature explanation. Internal to query/; thread-safe (pure function).
#pragma once

#include <cstdint>
#include <vector>

#include "core/query_request.h"
#include "query/exact.h"
#include "query/prepared_query.h"
#include "query/snapshot.h"

namespace bblib::query {

// `pool` holds every configuration that can rank at or above the last candidate.
Answer BuildAnswer(const Snapshot& snapshot, const PreparedQuery& query,
                   std::vector<ConfigResult> pool);

// The seeded uniform draw in [0, 1) of the `random` and `weighted` ballparks: splitmix64 of the
// seed, its top 53 bits scaled by 2^-53.
double SeededUniform(std::uint64_t seed);

}  // namespace bblib::query
