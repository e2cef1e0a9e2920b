// The exact phase of a query (SPEC section 4, steps 1-6, in double precision) for one
// configuration, and the ranking order. The scan only bounds Sim^State in fp32; every
// configuration that can reach the answer is evaluated here, so answers do not depend on the
// scan's rounding, order or pruning. Internal to query/; thread-safe (pure functions).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "query/block.h"
#include "query/block_scans.h"
#include "query/prepared_query.h"
#include "query/snapshot.h"

namespace bblib::query {

// Evaluations within kStateTie of a configuration's best Sim_e tie (SPEC section 4 step 3);
// configurations within kRankTie of each other's Sim rank by Sim^State, then name (step 5).
inline constexpr double kStateTie = 1e-6;
inline constexpr double kRankTie = 1e-9;

struct ConfigResult {
  std::uint32_t config = 0;
  std::uint32_t block = 0;
  std::uint32_t slot = 0;  // e_max, index into the block's slots
  double similarity = 0;
  double state_similarity = 0;
  double task_similarity = 0;
  double failure_rate = 0;
  bool rejected = false;
  // The configuration's name (owned by the snapshot): set by BuildAnswer for the results it
  // ranks (RanksBefore needs it), not by the exact phase (one cache miss per configuration).
  const std::string* name = nullptr;
};

// Evaluates the configuration of the `position`-th run of block `block`, over all its runs
// (Snapshot::config_blocks); nullopt when none of its evaluations is admitted (setups,
// prefer_real). `scan` (optional) holds the block's fp32 Sim_e from ScanBlock: when the
// configuration has this run only, Sim_e is then computed exactly only for the slots whose scan
// value is within the scan's error of the maximum (the only ones that can be or tie with
// e_max); the result is the same as without it.
// `block_bound(b)` is an upper bound of the Sim_e of block b's slots (as BoxUpperBounds
// computes them): a configuration with several runs visits its blocks best bound first, and
// reads a block where it has kScannedRuns runs or more from `block_scans`.
std::optional<ConfigResult> EvaluateConfiguration(
    const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t block,
    std::size_t position, const float* scan,
    const std::function<float(std::uint32_t)>& block_bound, BlockScans& block_scans);

// Sim_e of one slot: 1 - sum_i w_i (q_i - x_i)^2 / sum_i w_i, a missing feature counting as the
// policy's error; 1 when no state feature counts.
double StateSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Slot& slot);
// The same for slot `j` of `block`, from the block's slot-major bins (Block::slot_bins).
double StateSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Block& block,
                       std::uint32_t j);
// Sim^Task on a slot's means (SPEC section 4 step 4).
double TaskSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Slot& slot);

// True when `a` ranks before `b` (SPEC section 4 step 5).
bool RanksBefore(const ConfigResult& a, const ConfigResult& b);

}  // namespace bblib::query
