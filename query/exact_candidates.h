// Step 1 of the exact phase (SPEC section 4) for one run of a configuration: the admitted slots
// that can be or tie with its e_max, found from the run's fp32 scan values where it has them.
// EvaluateConfiguration (query/exact.h) calls it for each run it visits. Internal to query/;
// thread-safe (per-thread scratch buffers only).
#pragma once

#include <cstdint>
#include <vector>

#include "query/block.h"
#include "query/exact.h"
#include "query/prepared_query.h"
#include "query/scan.h"

namespace bblib::query {

// The margin below the best admitted scan value within which a slot can still be or tie with
// e_max: each scan value is within kScanSlack of its exact one.
inline constexpr float kCandidateMargin =
    static_cast<float>(2 * kScanSlack + kStateTie) + 1e-6f;

// Appends to `candidates` the admitted slots of [begin, end) of `block` that can be or tie with
// e_max among them (all admitted slots without `scan`). Returns the best admitted scan value
// (-2 without `scan` or admitted slots).
float CollectCandidates(const Block& block, std::uint32_t begin, std::uint32_t end,
                        const PreparedQuery& query, const float* scan,
                        std::vector<std::uint32_t>& candidates);

}  // namespace bblib::query
