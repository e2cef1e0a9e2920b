// Search::Visit (query/retrieve_search.h): one block's scan and the candidates it finds.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "query/exact.h"
#include "query/retrieve_search.h"
#include "query/scan.h"

namespace bblib::query {

// Scans one block: fp32 Sim_e of every slot (Sim <= Sim^State prunes the block), then the
// product bound per slot, then per configuration the exact phase when its bound can reach
// the threshold. With `lanes` (pruning), lanes whose bound is below the cut are not read.
// With `defer` (the seeds) the block's candidate slots wait in seed_slots.
void Search::Visit(std::uint32_t b, const LaneSet* lanes, bool defer) {
  const BlockRef& ref = refs_[b];
  if (!query_.all_admitted && !(ref.setup_bits & query_.admitted_bits)) {
    ++counters_.blocks_skipped;
    return;
  }
  const float* lane_bounds = nullptr;
  float cut = 0.0f;
  if (lanes != nullptr) {
    cut = LaneCut();
    if (lanes->max < cut) {
      ++counters_.blocks_skipped;
      return;
    }
    lane_bounds = lanes->bounds.data();
    for (std::uint32_t l = 0; l < ref.capacity / kLane; ++l) {
      ++(lane_bounds[l] < cut ? counters_.lanes_skipped : counters_.lanes_scanned);
    }
  }
  ++counters_.blocks_scanned;
  if (sims_.size() < ref.capacity) {
    sims_.resize(ref.capacity);
    products_.resize(ref.capacity);
  }
  // Most blocks hold no configuration that can reach the threshold: the block's maximum,
  // computed by the scan, decides.
  // (A seed of the full scan is scanned into block_scans, where the exact phase looks for
  // its blocks' scans: the same values.)
  float block_bound;
  const float* block_sims = sims_.data();
  if (defer && lanes == nullptr) {
    block_sims = block_scans_.Get(snapshot_, query_, b, &block_bound);
  } else {
    block_bound = ScanBlock(ref, *blocks_[b], query_, sims_.data(), lane_bounds, cut);
  }
  if (block_bound + kScanSlack < pool_.threshold() - kRankTie) return;
  // Then the product bound per slot (Sim <= (Sim_e + slack) * (Sim^Task_e + slack) of some
  // slot), first for the block, then per configuration.
  if (TaskScan(ref, query_, block_sims, products_.data(), lane_bounds, cut) <
      pool_.threshold() - kRankTie) {
    return;
  }
  // Candidates slot by slot: only lanes holding a slot at or above the cut are looked at,
  // and in them only slots at or above it.
  const float* product = products_.data();
  const std::uint32_t size = blocks_[b]->size;
  const float slot_cut = std::nextafter(static_cast<float>(pool_.threshold() - kRankTie),
                                        -std::numeric_limits<float>::infinity());
  // Without slots_wait (a library of few configurations), each configuration's best slot of
  // the block (the first of the highest bound) is offered once after the block's slots,
  // which is what offering them one by one leaves waiting: one offer per configuration of the
  // block instead of one per slot (a seed block's 128 slots of about ten configurations).
  const bool by_configuration = !slots_wait_;
  if (by_configuration) {
    if (++block_stamp_ == 0) {
      std::fill(best_stamp_.begin(), best_stamp_.end(), 0);
      block_stamp_ = 1;
    }
    touched_.clear();
  }
  const std::uint32_t* slot_configs = blocks_[b]->slot_configs.data();
  // Locals for the loop (none of these arrays is resized during a query): its stores and calls
  // cannot change them, so they stay in registers, as when they were thread_locals.
  const std::uint32_t epoch = epoch_;
  const std::uint32_t block_stamp = block_stamp_;
  const std::uint32_t* evaluated = evaluated_.data();
  std::uint32_t* best_stamp = best_stamp_.data();
  std::uint32_t* best_slot = best_slot_.data();
  float* best_bound = best_bound_.data();
  for (std::uint32_t lane_begin = 0; lane_begin < size; lane_begin += kLane) {
    const float* p = product + lane_begin;
    float lane_max = p[0];
    for (std::uint32_t k = 1; k < kLane; ++k) lane_max = std::max(lane_max, p[k]);
    if (!(lane_max >= slot_cut) || lane_max < 0) continue;
    for (std::uint32_t j = lane_begin; j < std::min(size, lane_begin + kLane); ++j) {
      const float bound = product[j];
      if (!(bound >= slot_cut) || bound < 0) continue;
      if (by_configuration) {
        const std::uint32_t config = slot_configs[j];
        if (evaluated[config] == epoch) continue;
        if (best_stamp[config] != block_stamp) {
          best_stamp[config] = block_stamp;
          best_bound[config] = bound;
          best_slot[config] = j;
          touched_.push_back(config);
        } else if (bound > best_bound[config]) {
          best_bound[config] = bound;
          best_slot[config] = j;
        }
      } else if (defer) {
        seed_slots_.push_back(SeedKey(bound, seed_places_.size()));
        seed_places_.emplace_back(b, j);
      } else {
        Offer(b, j, bound);
      }
    }
  }
  if (by_configuration) {
    for (std::uint32_t config : touched_) Offer(b, best_slot[config], best_bound[config]);
  }
  if (!defer) EvaluatePending(block_sims);
}

}  // namespace bblib::query
