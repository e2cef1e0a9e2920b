#include "query/retrieve.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "query/answer_builder.h"
#include "query/retrieve_search.h"
#include "query/scan.h"

namespace bblib::query {
namespace {

// Blocks ahead whose state the full scan prefetches (the hardware prefetcher alone falls
// behind: measured in docs/performance.md).
constexpr std::uint32_t kPrefetchDistance = 2;

}  // namespace

Result<Answer> Retrieve(const Snapshot& snapshot, const QueryRequest& request,
                        const RetrieveOptions& options, RetrieveStats* stats) {
  // The thread's prepared query, refilled: its vectors keep their capacity across queries.
  thread_local PreparedQuery prepared;
  BBLIB_RETURN_IF_ERROR(
      PrepareQueryInto(request, snapshot.schema(), snapshot.setups(), &prepared));
  const PreparedQuery& query = prepared;
  RetrieveStats local;
  RetrieveStats& counters = stats ? *stats : local;
  counters = {};

  thread_local SearchBuffers buffers;
  Search search(snapshot, query, request, options, counters, buffers);
  search.Run();
  return BuildAnswer(snapshot, query, search.Take());
}

Search::Search(const Snapshot& snapshot, const PreparedQuery& query, const QueryRequest& request,
               const RetrieveOptions& options, RetrieveStats& counters, SearchBuffers& buffers)
    : snapshot_(snapshot),
      query_(query),
      options_(options),
      counters_(counters),
      blocks_(snapshot.blocks()),
      refs_(snapshot.refs()),
      pool_(request.k, request.min_relative_similarity),
      features_(snapshot.schema().state.size()),
      evaluated_(buffers.evaluated),
      epoch_(buffers.epoch),
      pending_stamp_(buffers.pending_stamp),
      pending_index_(buffers.pending_index),
      batch_(buffers.batch),
      block_scans_(buffers.block_scans),
      seed_slots_(buffers.seed_slots),
      seed_places_(buffers.seed_places),
      best_stamp_(buffers.best_stamp),
      best_slot_(buffers.best_slot),
      touched_(buffers.touched),
      best_bound_(buffers.best_bound),
      block_stamp_(buffers.block_stamp),
      group_bounds_(buffers.group_bounds),
      bounds_(buffers.bounds),
      expanded_(buffers.expanded),
      slots_wait_(snapshot.configuration_count() > kFewConfigurations),
      count_(static_cast<std::uint32_t>(blocks_.size())),
      groups_(snapshot.group_count()),
      group_steps_((groups_ + kBoxGroup - 1) / kBoxGroup) {
  // Per configuration, evaluated by this query (epoch) and pending (batch).
  if (evaluated_.size() < snapshot_.configuration_count()) {
    evaluated_.resize(snapshot_.configuration_count(), 0);
  }
  if (++epoch_ == 0) {
    std::fill(evaluated_.begin(), evaluated_.end(), 0);
    epoch_ = 1;
  }
  if (pending_stamp_.size() < snapshot_.configuration_count()) {
    pending_stamp_.resize(snapshot_.configuration_count(), 0);
    pending_index_.resize(snapshot_.configuration_count(), 0);
  }
  NextBatch();
  block_scans_.Begin(snapshot_);
  seed_slots_.clear();  // (EvaluateSeeds empties them; this covers a query left by a throw)
  seed_places_.clear();
  if (!slots_wait_ && best_stamp_.size() < snapshot_.configuration_count()) {
    best_stamp_.resize(snapshot_.configuration_count(), 0);
    best_slot_.resize(snapshot_.configuration_count(), 0);
    best_bound_.resize(snapshot_.configuration_count(), 0);
  }

  // Bounds in two levels: one per group of kBoxGroup blocks (Snapshot::group_boxes), and the
  // blocks' own only in the groups that need them (Expand).
  group_bounds_.resize(group_steps_ * kBoxGroup);
  bounds_.resize(groups_ * kBoxGroup);
  expanded_.assign(groups_, 0);
  BoxUpperBounds(snapshot_.group_boxes().data(), group_steps_, features_, query_,
                 group_bounds_.data());
  // An upper bound of every evaluation's Sim_e (the best group's box), for SettleByTask.
  float best_group = 0;
  for (std::size_t g = 0; g < groups_; ++g) best_group = std::max(best_group, group_bounds_[g]);
  state_bound_ = std::min(static_cast<double>(best_group), 1.0 + kScanSlack);
  bound_of_block_ = [this](std::uint32_t b) {
    Expand(b / kBoxGroup);
    // A seed's bound is NaN (visited): its group's bound bounds it as well.
    const float bound = bounds_[b];
    return std::isnan(bound) ? group_bounds_[b / kBoxGroup] : bound;
  };
  // (Without a state feature every box bound is 1: nothing to prune.)
  prune_ = options_.block_pruning && !query_.state_features.empty() &&
           count_ >= options_.min_blocks_to_prune_per_feature * query_.state_features.size();
  SelectSeeds();
}

void Search::Run() {
  if (!prune_) {
    FullScan();
  } else {
    PrunedScan();
  }
}

// The seeds: the seed_limit most promising blocks (the highest bounds), scanned first so that
// the threshold is near its final value before the other blocks are scanned (their candidates,
// their lanes) or skipped. (Which blocks are seeds changes the work, never the answer.)
void Search::SelectSeeds() {
  // Four seeds; for the pruned scan of a library of many configurations two per queried state
  // feature, up to 16: the more dimensions, the more blocks the boxes cannot tell apart, and
  // the lower the k-th Sim of a few blocks' candidates (near queries at 1M evaluations with 8
  // features: 4 seeds left T at 0.88-0.93 against a final 0.98, and the scan after them
  // evaluated 21-93 configurations; 16 seeds, 11-29). A full scan or a library of few
  // configurations (settled by their task boxes) gains nothing from more.
  seed_limit_ = prune_ && snapshot_.configuration_count() > kFewConfigurations
                    ? std::clamp<std::size_t>(2 * query_.state_features.size(), 4, kMaxSeeds)
                    : 4;
  seed_count_ = 0;
  // Groups best first (a heap of their bounds) until no group left can hold a block above
  // the weakest seed: the seeds are then the seed_limit best blocks of the snapshot.
  thread_local std::vector<std::pair<float, std::uint32_t>> heap;
  heap.clear();
  for (std::size_t g = 0; g < groups_; ++g) {
    heap.emplace_back(group_bounds_[g], static_cast<std::uint32_t>(groups_ - 1 - g));
  }
  std::make_heap(heap.begin(), heap.end());  // highest bound, then lowest group index
  while (!heap.empty()) {
    if (seed_count_ == seed_limit_ && !(heap.front().first > bounds_[seeds_[seed_limit_ - 1]])) {
      break;
    }
    std::pop_heap(heap.begin(), heap.end());
    const std::size_t g = groups_ - 1 - heap.back().second;
    heap.pop_back();
    Expand(g);
    for (auto b = static_cast<std::uint32_t>(g * kBoxGroup);
         b < std::min<std::size_t>(count_, (g + 1) * kBoxGroup); ++b) {
      std::size_t at = seed_count_;
      while (at > 0 && bounds_[b] > bounds_[seeds_[at - 1]]) --at;
      if (at >= seed_limit_) continue;
      if (seed_count_ < seed_limit_) ++seed_count_;
      for (std::size_t i = seed_count_ - 1; i > at; --i) seeds_[i] = seeds_[i - 1];
      seeds_[at] = b;
    }
  }
}

// Every block is read: the seeds, then the others in memory order.
void Search::FullScan() {
  const PreparedQuery& query = query_;
  const auto& refs = refs_;
  const std::uint32_t count = count_;
  const std::uint32_t* seeds = seeds_;
  const std::size_t seed_count = seed_count_;
  for (std::size_t i = 0; i < seed_count; ++i) Visit(seeds[i], nullptr, /*defer=*/true);
  EvaluateSeeds();
  SettleByTask();
  for (std::uint32_t b = 0; b < count; ++b) {
    if (b + kPrefetchDistance < count) {
      PrefetchBlock(refs[b + kPrefetchDistance], query);
    }
    if (std::find(seeds, seeds + seed_count, b) != seeds + seed_count) continue;
    if (AllEvaluated()) break;
    Visit(b, nullptr);
  }
}

}  // namespace bblib::query
