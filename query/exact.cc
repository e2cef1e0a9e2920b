#include "query/exact.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "query/exact_candidates.h"
#include "query/scan.h"

namespace bblib::query {

namespace {

// SPEC section 4 eq. 1 on a slot's bins (schema state order, -1 where missing).
double StateSimilarityOfBins(const Snapshot& snapshot, const PreparedQuery& query,
                             const std::int32_t* bins) {
  // Sim_e = 1 - sum_i w_i (s_i - s_i^e)^2 / sum_i w_i.
  if (query.state_features.empty()) return 1.0;
  const auto& normalized = snapshot.normalized();
  double sum = 0;
  for (std::size_t a = 0; a < query.state_features.size(); ++a) {
    std::size_t f = query.state_features[a];
    int bin = bins[f];
    double error = query.missing_error;
    if (bin >= 0) {
      double d = query.state_targets[a] - normalized[f][static_cast<std::size_t>(bin)];
      error = d * d;
    }
    sum += query.state_weights[a] * error;
  }
  return 1.0 - sum / query.state_weight_sum;
}

}  // namespace

double StateSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Slot& slot) {
  return StateSimilarityOfBins(snapshot, query, slot.bins.data());
}

double StateSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Block& block,
                       std::uint32_t j) {
  return StateSimilarityOfBins(snapshot, query, block.slot_bins.data() + j * block.state_features);
}

double TaskSimilarity(const Snapshot& snapshot, const PreparedQuery& query, const Slot& slot) {
  // SPEC section 4 eq. 4: Sim^Task = 1 - sum_j w_j (p_j - p_j^e)^2 / sum_j w_j on e's means.
  if (query.task_features.empty()) return 1.0;
  const Schema& schema = snapshot.schema();
  double sum = 0;
  for (std::size_t a = 0; a < query.task_features.size(); ++a) {
    std::size_t j = query.task_features[a];
    const FeatureStats& stats = slot.stats[j];
    double error = query.missing_error;
    if (!stats.empty()) {
      double d = query.task_targets[a] - schema.performance[j].Normalize(stats.mean);
      error = d * d;
    }
    sum += query.task_weights[a] * error;
  }
  return 1.0 - sum / query.task_weight_sum;
}

namespace {

// Runs of up to this many slots are scanned from their slot-major bins (one cache line a slot),
// longer ones from the feature-major hot state (one line a feature for up to 16 slots): a
// configuration tried in a few contexts has runs of one or two slots in each of its blocks,
// and the exact phase of a cold query waits for every line it reads. (All runs from the bins
// was 2x slower on a library of few configurations, whose runs are long: session 6.)
constexpr std::uint32_t kRunFromBins = 2;

// The scan value of slots [begin, end) of `block` into out[begin, end): as ScanBlock computes
// it (within kScanSlack of the exact Sim_e), or for short runs the exact Sim_e rounded to fp32.
void ScanRun(const Snapshot& snapshot, const Block& block, std::uint32_t begin,
             std::uint32_t end, const PreparedQuery& query, float* out) {
  if (end - begin <= kRunFromBins) {
    for (std::uint32_t j = begin; j < end; ++j) {
      out[j] = static_cast<float>(StateSimilarity(snapshot, query, block, j));
    }
    return;
  }
  const auto missing = static_cast<float>(query.missing_error);
  for (std::uint32_t j = begin; j < end; ++j) {
    out[j] = ScanValueOfSlot(block.hot_state, block.capacity, query.state_features,
                             query.scan_targets, query.scan_weights, missing, j);
  }
}

// From this many runs of a configuration in one block, the exact phase reads the block's whole
// scan (BlockScans) rather than scanning each run: one vectorized pass over 128 slots costs
// about as much as four runs of one or two slots scanned one by one.
constexpr std::size_t kScannedRuns = 4;

}  // namespace

std::optional<ConfigResult> EvaluateConfiguration(
    const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t block_index,
    std::size_t position, const float* scan,
    const std::function<float(std::uint32_t)>& block_bound, BlockScans& block_scans) {
  const Block& first = *snapshot.blocks()[block_index];
  const std::uint32_t config = first.configs[position];
  // Step 1 over every run of the configuration: usually this one alone, with `scan`; when its
  // evaluations lie in several runs (several blocks, or contexts apart in this one), every
  // admitted slot of each run is a candidate (twins share a run, so admission stays per run).
  struct Candidate {
    std::uint32_t block, slot;
  };
  thread_local std::vector<Candidate> candidates;
  thread_local std::vector<std::uint32_t> run_candidates;
  candidates.clear();
  const auto& holders = snapshot.config_blocks(config);
  const auto [here, here_end] = first.Runs(config);
  if (holders.size() <= 1 && here_end - here == 1) {
    run_candidates.clear();
    CollectCandidates(first, first.offsets[position], first.offsets[position + 1], query, scan,
                      run_candidates);
    for (std::uint32_t j : run_candidates) candidates.push_back({block_index, j});
  } else {
    // Its blocks best box bound first, each run's slots scanned in fp32 from the block's hot
    // state: a block whose bound is below the best admitted value found so far, less the
    // margin, holds neither e_max nor a tie, and neither do the blocks after it. (A
    // configuration tried in a thousand contexts has runs in most blocks; near queries read a
    // few of them.)
    thread_local std::vector<std::uint64_t> order;  // BlockKey
    thread_local std::vector<float> run_scan;
    // A configuration in at least half the blocks walks the query's shared order of all
    // blocks (BlockScans::Ordered), skipping those it is not in; the others a heap of their
    // own blocks (a heap, not a sort: most holders of a large configuration are never
    // visited). Both visit its blocks in the same order.
    const bool shared_order = 2 * holders.size() >= snapshot.block_count();
    std::size_t next = 0;
    if (!shared_order) {
      order.clear();
      for (std::uint32_t b : holders) order.push_back(BlockKey(block_bound(b), b));
      std::make_heap(order.begin(), order.end());
    }
    float best = -2.0f;
    while (true) {
      double bound;
      std::uint32_t b;
      if (shared_order) {
        if (!block_scans.Ordered(next++, block_bound, &b, &bound)) break;
      } else {
        if (order.empty()) break;
        std::pop_heap(order.begin(), order.end());
        bound = KeyBound(order.back());
        b = KeyBlock(order.back());
        order.pop_back();
      }
      // (In the shared order, a block the configuration is not in ends the walk as well: the
      // blocks after it are bounded by its bound.)
      if (bound < static_cast<double>(best) - static_cast<double>(kCandidateMargin)) break;
      const Block& block = *snapshot.blocks()[b];
      const auto [runs, runs_end] = block.Runs(config);
      if (runs == runs_end) continue;  // (the shared order only)
      if (run_scan.size() < block.capacity) run_scan.resize(block.capacity);
      const float* values = static_cast<std::size_t>(runs_end - runs) >= kScannedRuns
                                ? block_scans.Get(snapshot, query, b)
                                : run_scan.data();
      for (const std::uint32_t* run = runs; run != runs_end; ++run) {
        const std::uint32_t r = *run;
        const std::uint32_t begin = block.offsets[r], end = block.offsets[r + 1];
        if (values == run_scan.data()) ScanRun(snapshot, block, begin, end, query, run_scan.data());
        // No slot of the run can come within the margin of the best: admission not needed.
        const float run_max = *std::max_element(values + begin, values + end);
        if (run_max < best - kCandidateMargin) continue;
        run_candidates.clear();
        const float run_best = CollectCandidates(block, block.offsets[r], block.offsets[r + 1],
                                                 query, values, run_candidates);
        if (run_best < best - kCandidateMargin) continue;  // nothing here can be e_max
        best = std::max(best, run_best);
        for (std::uint32_t j : run_candidates) candidates.push_back({b, j});
      }
    }
  }
  if (candidates.empty()) return std::nullopt;

  // Steps 2-3: Sim^State = max_e Sim_e; e_max among the ties by n, context, setup name.
  auto slot_of = [&](const Candidate& c) -> const Slot& {
    return snapshot.blocks()[c.block]->slots[c.slot];
  };
  thread_local std::vector<double> sims;
  sims.resize(candidates.size());
  double best = -1;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    sims[i] = StateSimilarity(snapshot, query, *snapshot.blocks()[candidates[i].block],
                              candidates[i].slot);
    best = std::max(best, sims[i]);
  }
  const auto& setups = snapshot.setups();
  std::size_t e_max = 0;
  bool have = false;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (sims[i] < best - kStateTie) continue;
    if (!have) {
      e_max = i;
      have = true;
      continue;
    }
    const Slot& a = slot_of(candidates[i]);
    const Slot& b = slot_of(candidates[e_max]);
    bool better = a.n != b.n ? a.n > b.n
                  : a.bins != b.bins ? a.bins < b.bins
                                     : setups[a.setup] < setups[b.setup];
    if (better) e_max = i;
  }

  // Steps 4-6: task similarity on e_max's means, the product, criticism.
  const Slot& chosen = slot_of(candidates[e_max]);
  ConfigResult result;
  result.config = config;
  result.block = candidates[e_max].block;
  result.slot = candidates[e_max].slot;
  result.state_similarity = best;
  result.task_similarity = TaskSimilarity(snapshot, query, chosen);
  result.similarity = result.state_similarity * result.task_similarity;
  result.failure_rate = chosen.n > 0 ? static_cast<double>(chosen.failures) /
                                           static_cast<double>(chosen.n)
                                     : 0.0;
  result.rejected = query.request->criticize && result.failure_rate > query.request->max_failure_rate;
  return result;
}

bool RanksBefore(const ConfigResult& a, const ConfigResult& b) {
  if (std::abs(a.similarity - b.similarity) > kRankTie) return a.similarity > b.similarity;
  if (a.state_similarity != b.state_similarity) return a.state_similarity > b.state_similarity;
  return *a.name < *b.name;
}

}  // namespace bblib::query
