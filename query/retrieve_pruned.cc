// Search::PrunedScan (query/retrieve_search.h): the scan with block pruning, after the seeds.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "query/cell_codes.h"
#include "query/exact.h"
#include "query/retrieve_search.h"
#include "query/scan.h"

namespace bblib::query {

void Search::PrunedScan() {
  const Snapshot& snapshot = snapshot_;
  const PreparedQuery& query = query_;
  const RetrieveOptions& options = options_;
  RetrieveStats& counters = counters_;
  const auto& blocks = blocks_;
  const auto& refs = refs_;
  const std::size_t features = features_;
  const std::vector<float>& group_bounds = group_bounds_;
  std::vector<float>& bounds = bounds_;
  const std::uint32_t count = count_;
  const std::size_t groups = groups_;
  const std::uint32_t* seeds = seeds_;
  const std::size_t seed_count = seed_count_;
  LaneSet ring[2];
  for (std::size_t i = 0; i < seed_count; ++i) {
    LanesOf(seeds[i], ring[0]);
    Visit(seeds[i], &ring[0], /*defer=*/true);
  }
  // A scanned seed is not visited again, even while the threshold is still -infinity (fewer
  // than k survivors so far): its bound becomes NaN, which no comparison admits.
  for (std::size_t i = 0; i < seed_count; ++i) {
    bounds[seeds[i]] = std::numeric_limits<float>::quiet_NaN();
  }
  // The seeds' candidates, best first: their threshold decides which blocks are listed.
  EvaluateSeeds();
  SettleByTask();
  auto reachable = [&](std::uint32_t b) {
    return bounds[b] >= pool_.threshold() - kRankTie;
  };
  // The blocks reachable at the seeds' threshold, in order (the threshold only rises, so
  // each is checked again before its scan). They are scattered, so the scan runs a two-stage
  // prefetch: the lane boxes kBoxAhead blocks ahead, then the next block's lane bounds and
  // the state and task lines of its lanes that pass, while the current one is scanned.
  // (In float, rounded down: a block listed here is still checked in double before its
  // scan; NaN, the seeds, fails the compare. A group below the cut skips its 16 blocks.)
  thread_local std::vector<std::uint32_t> list;
  list.clear();
  const float list_cut = std::nextafter(static_cast<float>(pool_.threshold() - kRankTie),
                                        -std::numeric_limits<float>::infinity());
  {
    list.resize(count);  // at most every block; written through a pointer, then cut
    std::uint32_t* out = list.data();
    std::size_t listed = 0;
    const float* group_bound = group_bounds.data();
    for (std::size_t g = 0; g < groups; ++g) {
      if (!(group_bound[g] >= list_cut)) continue;
      Expand(g);
      const float* bound = bounds.data();
      const auto end = static_cast<std::uint32_t>(std::min<std::size_t>(count, (g + 1) * kBoxGroup));
      for (auto b = static_cast<std::uint32_t>(g * kBoxGroup); b < end; ++b) {
        out[listed] = b;
        listed += bound[b] >= list_cut ? 1 : 0;
      }
    }
    list.resize(listed);
  }
  counters.blocks_skipped += count - seed_count - list.size();
  // Best first, in kOrderBuckets bands of the bound between the seeds' threshold and the
  // highest bound, in index order within a band (the blocks of one band are near each other
  // on the Morton curve): the threshold reaches its final value early, and once a band's
  // highest bound cannot reach it, neither can any block after it.
  constexpr int kOrderBuckets = 16;
  float highest = -std::numeric_limits<float>::infinity();
  for (std::uint32_t b : list) highest = std::max(highest, bounds[b]);
  const float top = highest;
  const float floor_bound = static_cast<float>(std::max(pool_.threshold() - kRankTie, -1.0));
  const float width = (top - floor_bound) / kOrderBuckets;
  auto band = [&](std::uint32_t b) {
    if (!(width > 0)) return 0;
    return std::clamp(static_cast<int>((top - bounds[b]) / width), 0, kOrderBuckets - 1);
  };
  // rest[k]: the highest bound in bands k and after (exact, whatever the rounding of band()).
  float rest[kOrderBuckets + 1];
  std::fill(rest, rest + kOrderBuckets + 1, -std::numeric_limits<float>::infinity());
  // list_band[i]: the band of list[i] (computed once per listed block).
  thread_local std::vector<std::uint8_t> bands, list_band;
  {  // a counting sort by band, stable
    std::size_t starts[kOrderBuckets + 1] = {};
    bands.resize(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const int k = band(list[i]);
      bands[i] = static_cast<std::uint8_t>(k);
      ++starts[k + 1];
      rest[k] = std::max(rest[k], bounds[list[i]]);
    }
    for (int k = kOrderBuckets - 1; k >= 0; --k) rest[k] = std::max(rest[k], rest[k + 1]);
    for (int i = 0; i < kOrderBuckets; ++i) starts[i + 1] += starts[i];
    thread_local std::vector<std::uint32_t> ordered;
    ordered.resize(list.size());
    list_band.resize(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::size_t at = starts[bands[i]]++;
      ordered[at] = list[i];
      list_band[at] = bands[i];
    }
    list.swap(ordered);
  }
  // With a threshold from the seeds, the blocks listed are read as cell codes first
  // (query/cell_codes.h): only the configurations of the slots whose cells can reach the
  // threshold are evaluated (exactly, without the block's scan values), and the block's fp32
  // state is not read. Without one (fewer than k survivors so far), lanes as below.
  thread_local CellFilter cells;
  thread_local std::vector<CellCandidate> passed;
  double prepared_cut = pool_.threshold() - kRankTie;
  const bool use_cells =
      options.cell_filter && cells.Prepare(query, snapshot.normalized(), features, prepared_cut);
  if (use_cells) {
    constexpr std::size_t kCellsAhead = 12;
    // Up to kCellBacklog candidates wait; past that the best of them is evaluated. So
    // candidates are evaluated about best bound first over the whole scan, and the weaker
    // ones wait until the threshold has risen past them (fewer evaluations than block by
    // block), while the threshold still rises early enough to end the scan and to remake
    // the tables soon.
    constexpr std::size_t kCellBacklog = 16;
    for (std::size_t i = 0; i < std::min(list.size(), kCellsAhead); ++i) {
      cells.Prefetch(refs[list[i]]);
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (AllEvaluated() ||
          (!reachable(list[i]) && rest[list_band[i]] < pool_.threshold() - kRankTie)) {
        counters.blocks_skipped += list.size() - i;
        break;
      }
      if (i + kCellsAhead < list.size()) cells.Prefetch(refs[list[i + kCellsAhead]]);
      if (i + 3 * kCellsAhead < list.size()) {
        const char* ref_at = reinterpret_cast<const char*>(&refs[list[i + 3 * kCellsAhead]]);
        __builtin_prefetch(ref_at);
        __builtin_prefetch(ref_at + sizeof(BlockRef) - 1);
      }
      const std::uint32_t b = list[i];
      const BlockRef& ref = refs[b];
      if (!reachable(b) || (!query.all_admitted && !(ref.setup_bits & query.admitted_bits))) {
        ++counters.blocks_skipped;
        continue;
      }
      ++counters.blocks_scanned;
      ++counters.cell_blocks;
      passed.clear();
      cells.Candidates(ref, ref.size, passed, options.portable_cells);
      counters.cell_candidates += passed.size();
      const float slot_cut = std::nextafter(static_cast<float>(pool_.threshold() - kRankTie),
                                            -std::numeric_limits<float>::infinity());
      const auto slack = static_cast<float>(kScanSlack);
      // A slot the cells let through is bounded again from its own values (Sim_e exactly
      // from its bins, Sim^Task_e in fp32 from the block's means, as TaskScan does): the
      // cells are coarse, and each candidate costs an exact evaluation.
      for (const CellCandidate& c : passed) {
        if (!(c.bound >= slot_cut)) continue;
        const Block& block = *blocks[b];
        if (!query.all_admitted && !query.admitted[block.setup[c.slot]]) continue;
        const double state = StateSimilarity(snapshot, query, block, c.slot);
        const float bound = (static_cast<float>(std::max(state, 0.0)) + slack) *
                            (std::max(TaskScanValue(ref, query, c.slot), 0.0f) + slack);
        if (!(bound >= slot_cut)) continue;
        Offer(b, c.slot, std::min(bound, c.bound));
      }
      while (pending_.size() > kCellBacklog) EvaluateBest();
      // The tables were made for the threshold of their time; once it has risen enough,
      // tables for the new one let fewer slots through.
      const double cut = pool_.threshold() - kRankTie;
      if (1 - cut < 0.8 * (1 - prepared_cut)) {
        cells.Prepare(query, snapshot.normalized(), features, cut);
        prepared_cut = cut;
      }
    }
    // The candidates still waiting, best bound first (those below the threshold never).
    EvaluatePending(nullptr);
  } else {
    constexpr std::size_t kBoxAhead = 4;
    for (std::size_t i = 0; i < std::min(list.size(), kBoxAhead); ++i) {
      PrefetchLaneBoxes(refs[list[i]], query, features);
    }
    if (!list.empty()) LanesOf(list[0], ring[0]);
    for (std::size_t i = 0; i < list.size(); ++i) {
      // When no block of this band or a later one can reach the threshold, the scan ends.
      if (AllEvaluated() ||
          (!reachable(list[i]) && rest[list_band[i]] < pool_.threshold() - kRankTie)) {
        counters.blocks_skipped += list.size() - i;
        break;
      }
      if (i + kBoxAhead < list.size() && reachable(list[i + kBoxAhead])) {
        PrefetchLaneBoxes(refs[list[i + kBoxAhead]], query, features);
      }
      if (i + 1 < list.size() && reachable(list[i + 1])) {
        LaneSet& next = ring[(i + 1) % 2];
        LanesOf(list[i + 1], next);
        PrefetchLanes(refs[list[i + 1]], query, next.bounds.data(), LaneCut());
      }
      if (reachable(list[i])) {
        Visit(list[i], &ring[i % 2]);
      } else {
        ++counters.blocks_skipped;
      }
    }
  }
}

}  // namespace bblib::query
