// Search's candidates (query/retrieve_search.h): configurations whose product bound can reach the
// threshold are evaluated exactly best bound first, so that the threshold rises as fast as it
// can and weaker candidates meet it at its highest: each block's right after its scan (with the
// block's scan values), the seed blocks' together. A candidate whose bound is below the
// threshold when its turn comes is dropped, with all after it (the threshold only rises), so
// the order changes the work, never the answer. (Holding candidates across all blocks, to
// evaluate only those above every block not scanned yet, evaluated fewer but let the threshold
// rise later: more blocks and lanes were read, 3.5-3.9x instead of 4.5x on near queries.)
#include <algorithm>
#include <cstdint>
#include <limits>

#include "query/exact.h"
#include "query/retrieve_search.h"

namespace bblib::query {

// `block_sims`: the scan of the block every pending candidate belongs to, or null
// (EvaluateConfiguration gives the same result either way).
void Search::EvaluatePending(const float* block_sims) {
  const Weaker weaker;
  // One make_heap (linear) rather than a push_heap per candidate: the seeds, scanned while
  // the threshold is still -infinity, give hundreds.
  std::make_heap(pending_.begin(), pending_.end(), weaker);
  while (!pending_.empty()) {
    std::pop_heap(pending_.begin(), pending_.end(), weaker);
    const Candidate candidate = pending_.back();
    pending_.pop_back();
    if (candidate.bound < pool_.threshold() - kRankTie) {
      pending_.clear();
      break;
    }
    // A configuration with runs in several blocks (or several runs in one) is evaluated
    // once, on the first of its runs that reaches its turn.
    const std::uint32_t config = blocks_[candidate.block]->configs[candidate.run];
    if (evaluated_[config] == epoch_) continue;
    evaluated_[config] = epoch_;
    ++evaluated_count_;
    ++counters_.configurations_evaluated;
    if (auto result = EvaluateConfiguration(snapshot_, query_, candidate.block, candidate.run,
                                            block_sims, bound_of_block_, block_scans_)) {
      pool_.Add(*result);
    }
  }
  NextBatch();
}

// Slot j of block b, whose bound reaches the threshold, makes its configuration a
// candidate unless it is evaluated already; one candidate per configuration (its best run)
// waits, however many of its slots pass. The run of a slot is looked up (binary search)
// only when it becomes its configuration's candidate. (A block holds about a hundred runs,
// mostly of a slot or a few, and in a library of a few configurations tried in many
// contexts most of them belong to evaluated ones.)
void Search::Offer(std::uint32_t b, std::uint32_t j, float bound) {
  const std::uint32_t config = blocks_[b]->slot_configs[j];
  if (evaluated_[config] == epoch_) return;
  const BlockRef& ref = refs_[b];
  auto run_of = [&] {
    return static_cast<std::uint32_t>(
        std::upper_bound(ref.offsets + 1, ref.offsets + ref.runs + 1, j) - (ref.offsets + 1));
  };
  if (pending_stamp_[config] == batch_) {
    Candidate& waiting = pending_[pending_index_[config]];
    if (bound > waiting.bound) waiting = {bound, b, run_of()};
    return;
  }
  pending_stamp_[config] = batch_;
  pending_index_[config] = static_cast<std::uint32_t>(pending_.size());
  pending_.push_back({bound, b, run_of()});
}

// The seeds are scanned while the threshold is still -infinity, so every slot of theirs is a
// candidate (thousands with 16 seeds): they wait as slots, not configurations, and only
// those popped best first before the threshold passes them cost a look at the per-
// configuration arrays and a run search.
// (With few configurations the per-configuration arrays stay in cache, and most seed slots
// belong to a handful of configurations: they are offered as configurations.)
void Search::EvaluateSeeds() {
  if (!slots_wait_) {
    EvaluatePending(nullptr);
    return;
  }
  // Best first. The slots with a bound of at least 0.9 of the best come first, in a heap of
  // their own: the threshold passes the rest after a few dozen slots on near queries, so the
  // others are ordered only when it does not (the order is the same either way).
  std::uint64_t best_key = 0;
  for (std::uint64_t key : seed_slots_) best_key = std::max(best_key, key);
  const std::uint64_t pivot = SeedKey(0.9f * SeedBound(best_key), 0xFFFFFFFFu);
  auto begin = seed_slots_.begin();
  auto end = std::partition(begin, seed_slots_.end(), [pivot](std::uint64_t key) {
    return key >= pivot;
  });
  const auto strong_end = end;  // pops leave the spent slots in [begin, strong_end)
  bool rest_ordered = false;
  std::make_heap(begin, end);
  while (true) {
    if (begin == end) {
      if (rest_ordered || strong_end == seed_slots_.end()) break;
      rest_ordered = true;  // the rest, once the strong ones are spent
      begin = strong_end;
      end = seed_slots_.end();
      std::make_heap(begin, end);
    }
    std::pop_heap(begin, end);
    --end;
    const Candidate candidate = SeedSlot(*end);
    if (candidate.bound < pool_.threshold() - kRankTie) break;
    const Block& block = *blocks_[candidate.block];
    const std::uint32_t config = block.slot_configs[candidate.run];
    if (evaluated_[config] == epoch_) continue;
    evaluated_[config] = epoch_;
    ++evaluated_count_;
    ++counters_.configurations_evaluated;
    const BlockRef& ref = refs_[candidate.block];
    const auto run = static_cast<std::uint32_t>(
        std::upper_bound(ref.offsets + 1, ref.offsets + ref.runs + 1, candidate.run) -
        (ref.offsets + 1));
    if (auto result = EvaluateConfiguration(snapshot_, query_, candidate.block, run, nullptr,
                                            bound_of_block_, block_scans_)) {
      pool_.Add(*result);
    }
  }
  seed_slots_.clear();
  seed_places_.clear();
}

// The best of the pending candidates (the cell filter's backlog), evaluated unless it is below
// the threshold, and then none of them can reach it.
void Search::EvaluateBest() {
  const Weaker weaker;
  std::size_t best = 0;
  for (std::size_t i = 1; i < pending_.size(); ++i) {
    if (weaker(pending_[best], pending_[i])) best = i;
  }
  const Candidate candidate = pending_[best];
  const Candidate& last = pending_.back();
  pending_index_[blocks_[last.block]->configs[last.run]] = static_cast<std::uint32_t>(best);
  pending_[best] = last;
  pending_.pop_back();
  if (candidate.bound < pool_.threshold() - kRankTie) {  // nor can any other pending one
    pending_.clear();
    NextBatch();
    return;
  }
  const std::uint32_t config = blocks_[candidate.block]->configs[candidate.run];
  evaluated_[config] = epoch_;  // (it waited, so it was not evaluated; no longer pending)
  ++evaluated_count_;
  ++counters_.configurations_evaluated;
  if (auto result = EvaluateConfiguration(snapshot_, query_, candidate.block, candidate.run,
                                          nullptr, bound_of_block_, block_scans_)) {
    pool_.Add(*result);
  }
}

// A library of few configurations: once the seeds have set the threshold, every
// configuration whose task box cannot reach it is settled (Sim = Sim^State * Sim^Task, both
// in [0, 1], with Sim^Task bounded by Snapshot::TaskUpperBound and Sim^State by the best
// block box, `state_bound`), so that the scan ends as soon as the others are evaluated. (A
// robot's own library: a few gaits tried in a thousand contexts each, told apart by the
// velocities they walk at.)
void Search::SettleByTask() {
  if (snapshot_.configuration_count() > kFewConfigurations) return;
  // (Without a threshold yet, -infinity: only those without any (admitted) evaluation,
  // which are never candidates.)
  const double cut = pool_.threshold() - kRankTie;
  for (std::uint32_t c = 0; c < snapshot_.configuration_count(); ++c) {
    if (evaluated_[c] == epoch_) continue;
    const double task_bound = snapshot_.TaskUpperBound(c, query_);  // -inf: no evaluation
    if ((!query_.all_admitted && !(snapshot_.ConfigSetupBits(c) & query_.admitted_bits)) ||
        task_bound == -std::numeric_limits<double>::infinity() ||
        state_bound_ * (std::max(task_bound, 0.0) + kTaskBoundSlack) < cut) {
      evaluated_[c] = epoch_;
      ++evaluated_count_;
    }
  }
}

}  // namespace bblib::query
