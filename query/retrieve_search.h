// The search of one Retrieve call (query/retrieve.h): the seed blocks, then the full scan or the
// pruned one, and the candidates they hand to the exact phase best bound first. Split by stage:
// query/retrieve.cc (setup, the block bounds, the seeds, the full scan), retrieve_scan.cc (one
// block's scan and its candidates), retrieve_candidates.cc (the candidates' exact evaluation),
// retrieve_pruned.cc (the pruned scan). Internal to query/; not thread-safe: one per query, on
// the querying thread, with that thread's SearchBuffers.
// The stages were lambdas of one function. FullScan and PrunedScan (that function's own loops)
// first bind the members they use to locals of its names, and Visit binds those of its slot loop,
// so that the loops are its code and read those from registers: a member is reloaded through
// `this` after every call and store, and a SearchBuffers member through one more pointer than
// the thread_locals they were.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "core/query_request.h"
#include "query/exact.h"
#include "query/prepared_query.h"
#include "query/retrieve.h"
#include "query/retrieve_pool.h"
#include "query/scan.h"
#include "query/snapshot.h"

namespace bblib::query {

// Up to this many configurations, those whose task box cannot reach the threshold are settled
// after the seeds (one TaskUpperBound each); kTaskBoundSlack covers its double rounding.
inline constexpr std::size_t kFewConfigurations = 256;
inline constexpr double kTaskBoundSlack = 1e-12;
// At most this many seed blocks (Search's constructor chooses how many).
inline constexpr std::size_t kMaxSeeds = 16;

// The buffers of a thread's queries, kept across them: their capacity, and stamps compared
// with an epoch so that a query costs no O(configurations) clearing.
struct SearchBuffers {
  // evaluated[c] == epoch: configuration c was evaluated by this query (with pending_stamp and
  // pending_index, 12 bytes per configuration per querying thread: 3 MB a thread at 250 000
  // configurations).
  std::vector<std::uint32_t> evaluated;
  std::uint32_t epoch = 0;
  // pending_stamp[c] == batch: configuration c is pending, at pending_index[c].
  std::vector<std::uint32_t> pending_stamp, pending_index;
  std::uint32_t batch = 0;
  BlockScans block_scans;
  std::vector<std::uint64_t> seed_slots;  // SeedKey(bound, index in seed_places)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seed_places;  // block, slot
  // Per configuration, for Visit's offers by configuration: its best bound and slot in the
  // current block (valid where best_stamp[c] == block_stamp), and the configurations seen.
  std::vector<std::uint32_t> best_stamp, best_slot, touched;
  std::vector<float> best_bound;
  std::uint32_t block_stamp = 0;
  // Upper bounds of the groups of kBoxGroup blocks and of the blocks (`expanded` groups only).
  std::vector<float> group_bounds, bounds;
  std::vector<std::uint8_t> expanded;
};

// A seed slot waiting for its turn, as one integer: its bound's bits above the complement of
// its index in the arrival order, so that the heap of thousands of them compares integers
// (a higher bound first, then the earlier arrival; the order changes the work, never the
// answer). `bound` >= 0 (the scan drops the others), so its bits order like its value.
inline std::uint64_t SeedKey(float bound, std::size_t index) {
  const float positive = bound + 0.0f;  // -0 becomes +0
  std::uint32_t bits;
  std::memcpy(&bits, &positive, sizeof(bits));
  return (std::uint64_t{bits} << 32) | (0xFFFFFFFFu - static_cast<std::uint32_t>(index));
}

inline float SeedBound(std::uint64_t key) {
  float bound;
  const auto bits = static_cast<std::uint32_t>(key >> 32);
  std::memcpy(&bound, &bits, sizeof(bound));
  return bound;
}

class Search {
 public:
  // Sets up the query's state in `buffers` and chooses the seed blocks.
  Search(const Snapshot& snapshot, const PreparedQuery& query, const QueryRequest& request,
         const RetrieveOptions& options, RetrieveStats& counters, SearchBuffers& buffers);
  Search(const Search&) = delete;
  Search& operator=(const Search&) = delete;

  // Scans the snapshot (the full scan or the pruned one) and evaluates the candidates.
  void Run();
  // The configurations evaluated that can rank (Pool::Take).
  std::vector<ConfigResult> Take() { return pool_.Take(); }

 private:
  // The lane bounds of one block, for the pruned scan (computed one block ahead of its scan).
  struct LaneSet {
    std::vector<float> bounds;
    float max = 0;
  };
  // Slot or run `run` of block `block`, a candidate of the exact phase with its product bound.
  struct Candidate {
    float bound;
    std::uint32_t block, run;
  };
  struct Weaker {
    bool operator()(const Candidate& x, const Candidate& y) const {
      if (x.bound != y.bound) return x.bound < y.bound;
      return x.block != y.block ? x.block > y.block : x.run > y.run;
    }
  };

  void LanesOf(std::uint32_t b, LaneSet& set) const {
    set.bounds.resize(std::size_t{refs_[b].lane_groups} * kLane);
    set.max = LaneUpperBounds(refs_[b], query_, features_, set.bounds.data());
  }
  // The cut on lane bounds leaves kStateTie below the ranking cut: a skipped slot's Sim_e is
  // below every kept configuration's Sim^State - kStateTie, so it could not be its e_max.
  float LaneCut() const {
    return static_cast<float>(pool_.threshold() - kRankTie - kStateTie - 1e-7);
  }
  // Once every configuration is evaluated, no block can add anything (k at or above the
  // number of configurations of a small library).
  bool AllEvaluated() const { return evaluated_count_ == snapshot_.configuration_count(); }
  void NextBatch() {
    if (++batch_ == 0) {
      std::fill(pending_stamp_.begin(), pending_stamp_.end(), 0);
      batch_ = 1;
    }
  }
  // The block bounds of group g, computed on first use.
  void Expand(std::size_t g) {
    if (expanded_[g]) return;
    expanded_[g] = 1;
    BoxUpperBounds(snapshot_.boxes().data() + g * 3 * features_ * kBoxGroup, 1, features_,
                   query_, bounds_.data() + g * kBoxGroup);
  }
  Candidate SeedSlot(std::uint64_t key) const {
    const auto& [block, slot] =
        seed_places_[0xFFFFFFFFu - static_cast<std::uint32_t>(key & 0xFFFFFFFFu)];
    return Candidate{SeedBound(key), block, slot};
  }

  // retrieve.cc
  void SelectSeeds();
  void FullScan();
  // retrieve_scan.cc
  void Visit(std::uint32_t b, const LaneSet* lanes, bool defer = false);
  // retrieve_candidates.cc
  void EvaluatePending(const float* block_sims);
  void Offer(std::uint32_t b, std::uint32_t j, float bound);
  void EvaluateSeeds();
  void EvaluateBest();
  void SettleByTask();
  // retrieve_pruned.cc
  void PrunedScan();

  const Snapshot& snapshot_;
  const PreparedQuery& query_;
  const RetrieveOptions& options_;
  RetrieveStats& counters_;
  const std::vector<std::shared_ptr<const Block>>& blocks_;
  const std::vector<BlockRef>& refs_;
  Pool pool_;
  std::vector<float> sims_, products_;
  std::size_t features_;
  // A block's bound for the exact phase (Expand, then the block's or, for a seed, its group's).
  std::function<float(std::uint32_t)> bound_of_block_;
  std::vector<Candidate> pending_;  // made a max-heap under Weaker when evaluated
  std::size_t evaluated_count_ = 0;
  // SearchBuffers' members, by their names there.
  std::vector<std::uint32_t>& evaluated_;
  std::uint32_t& epoch_;
  std::vector<std::uint32_t>& pending_stamp_;
  std::vector<std::uint32_t>& pending_index_;
  std::uint32_t& batch_;
  BlockScans& block_scans_;
  std::vector<std::uint64_t>& seed_slots_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& seed_places_;
  std::vector<std::uint32_t>& best_stamp_;
  std::vector<std::uint32_t>& best_slot_;
  std::vector<std::uint32_t>& touched_;
  std::vector<float>& best_bound_;
  std::uint32_t& block_stamp_;
  std::vector<float>& group_bounds_;
  std::vector<float>& bounds_;
  std::vector<std::uint8_t>& expanded_;
  // Seed slots wait as slots (SeedKey), not configurations: a library of many configurations.
  bool slots_wait_;
  std::uint32_t count_;  // blocks
  std::size_t groups_;   // groups of kBoxGroup blocks
  std::size_t group_steps_;
  double state_bound_ = 0;  // an upper bound of every evaluation's Sim_e, for SettleByTask
  bool prune_ = false;
  std::size_t seed_limit_ = 0;
  std::uint32_t seeds_[kMaxSeeds];
  std::size_t seed_count_ = 0;
};

}  // namespace bblib::query
