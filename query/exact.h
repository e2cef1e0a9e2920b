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

// Whole-block fp32 scans (ScanBlock) for the exact phase, kept for one query on one thread: a
// configuration tried in many contexts has several runs in most blocks it is in, and the
// configurations of such a library share those blocks, so each block is scanned once per query
// with the vectorized kernel instead of run by run. Not thread-safe: one per querying thread.
class BlockScans {
 public:
  // Forgets the previous query's scans.
  void Begin(const Snapshot& snapshot);
  // The scan values of block `b`'s slots under `query` (ScanBlock without lanes).
  const float* Get(const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t b);
  // The same, with ScanBlock's return value (the scan's maximum) in `*max`: the query's seed
  // blocks are scanned here, so that the exact phase, which visits the best blocks first,
  // finds their scans made.
  const float* Get(const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t b,
                   float* max);
  // The i-th block of the snapshot in the exact phase's visiting order (highest `block_bound`
  // first, then the lowest index), with its bound in `*bound`; false past the last block. Made
  // on first use in a query and extended as far as asked (a heap of every block's bound), so
  // that configurations with runs in most blocks share one order instead of each making a heap
  // of its own blocks (a library of ten configurations tried in a thousand contexts: 79 blocks
  // each, of which the first six or so are visited).
  bool Ordered(std::size_t i, const std::function<float(std::uint32_t)>& block_bound,
               std::uint32_t* block, double* bound);

 private:
  std::uint32_t epoch_ = 0;
  std::size_t block_count_ = 0;
  bool order_made_ = false;
  std::vector<std::uint64_t> order_heap_, ordered_;  // exact.cc's BlockKey
  std::vector<std::uint32_t> stamp_, slice_;  // per block: scanned in this epoch, into slice
  std::vector<std::vector<float>> slices_;    // reused across queries; never reallocated
  std::vector<float> maxima_;                 // per slice, ScanBlock's return value
  std::size_t used_ = 0;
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
