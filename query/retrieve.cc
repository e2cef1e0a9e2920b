#include "query/retrieve.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "query/answer_builder.h"
#include "query/cell_codes.h"
#include "query/exact.h"
#include "query/scan.h"

namespace bblib::query {
namespace {

// Blocks ahead whose state the full scan prefetches (the hardware prefetcher alone falls
// behind: measured in docs/performance.md).
constexpr std::uint32_t kPrefetchDistance = 2;

// Up to this many configurations, those whose task box cannot reach the threshold are settled
// after the seeds (one TaskUpperBound each); kTaskBoundSlack covers its double rounding.
constexpr std::size_t kFewConfigurations = 256;
constexpr double kTaskBoundSlack = 1e-12;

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

// The configurations evaluated exactly, and the pruning threshold they imply.
class Pool {
 public:
  Pool(int k, double min_relative) : k_(static_cast<std::size_t>(k)), min_relative_(min_relative) {}

  // A lower bound of the Sim of the last candidate the answer will return: the current k-th
  // survivor's Sim, and min_relative_similarity times the best survivor's (SPEC section 4
  // step 7). Configurations with Sim < threshold - kRankTie rank below every candidate.
  double threshold() const { return threshold_; }

  void Add(const ConfigResult& result) {
    results_.push_back(result);
    if (!result.rejected) {
      best_ = std::max(best_, result.similarity);
      auto at = std::lower_bound(top_.begin(), top_.end(), result.similarity, std::greater<>());
      top_.insert(at, result.similarity);
      if (top_.size() > k_) top_.pop_back();
      double kth = top_.size() == k_ ? top_.back() : -std::numeric_limits<double>::infinity();
      threshold_ = std::max(kth, min_relative_ * best_);
    }
    if (results_.size() > 4 * k_ + 4096) Compact();
  }

  std::vector<ConfigResult> Take() {
    Compact();
    return std::move(results_);
  }

 private:
  void Compact() {
    double cut = threshold_ - kRankTie;
    std::erase_if(results_, [cut](const ConfigResult& r) { return r.similarity < cut; });
  }

  std::size_t k_;
  double min_relative_;
  double best_ = -std::numeric_limits<double>::infinity();
  double threshold_ = -std::numeric_limits<double>::infinity();
  std::vector<double> top_;  // the best survivors' Sim, descending, at most k
  std::vector<ConfigResult> results_;
};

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

  const auto& blocks = snapshot.blocks();
  const auto& refs = snapshot.refs();
  Pool pool(request.k, request.min_relative_similarity);
  std::vector<float> sims, products;

  // The lane bounds of one block, for the pruned scan (computed one block ahead of its scan).
  struct LaneSet {
    std::vector<float> bounds;
    float max = 0;
  };
  const std::size_t features = snapshot.schema().state.size();
  auto lanes_of = [&](std::uint32_t b, LaneSet& set) {
    set.bounds.resize(std::size_t{refs[b].lane_groups} * kLane);
    set.max = LaneUpperBounds(refs[b], query, features, set.bounds.data());
  };
  // The cut on lane bounds leaves kStateTie below the ranking cut: a skipped slot's Sim_e is
  // below every kept configuration's Sim^State - kStateTie, so it could not be its e_max.
  auto lane_cut = [&] {
    return static_cast<float>(pool.threshold() - kRankTie - kStateTie - 1e-7);
  };

  // Configurations whose product bound can reach the threshold (candidates) are evaluated
  // exactly best bound first, so that the threshold rises as fast as it can and weaker
  // candidates meet it at its highest: each block's right after its scan (with the block's scan
  // values), the seed blocks' together. A candidate whose bound is below the threshold when
  // its turn comes is dropped, with all after it (the threshold only rises), so the order
  // changes the work, never the answer. (Holding candidates across all blocks, to evaluate only
  // those above every block not scanned yet, evaluated fewer but let the threshold rise later:
  // more blocks and lanes were read, 3.5-3.9x instead of 4.5x on near queries.)
  // A block's bound for the exact phase (set once the bound arrays exist, below).
  std::function<float(std::uint32_t)> bound_of_block;
  struct Candidate {
    float bound;
    std::uint32_t block, run;
  };
  auto weaker = [](const Candidate& x, const Candidate& y) {
    if (x.bound != y.bound) return x.bound < y.bound;
    return x.block != y.block ? x.block > y.block : x.run > y.run;
  };
  std::vector<Candidate> pending;  // made a max-heap under `weaker` when evaluated
  // evaluated[c] == epoch: configuration c was evaluated by this query (per thread, so that a
  // query costs no O(configurations) clearing; with pending_stamp and pending_index below, 12
  // bytes per configuration per querying thread: 3 MB a thread at 250 000 configurations).
  thread_local std::vector<std::uint32_t> evaluated;
  // Once every configuration is evaluated, no block can add anything (k at or above the
  // number of configurations of a small library).
  std::size_t evaluated_count = 0;
  auto all_evaluated = [&] { return evaluated_count == snapshot.configuration_count(); };
  thread_local std::uint32_t epoch = 0;
  if (evaluated.size() < snapshot.configuration_count()) {
    evaluated.resize(snapshot.configuration_count(), 0);
  }
  if (++epoch == 0) {
    std::fill(evaluated.begin(), evaluated.end(), 0);
    epoch = 1;
  }
  // pending_stamp[c] == batch: configuration c is pending, at pending_index[c]; one candidate
  // per configuration (its best run) waits, however many of its runs pass.
  thread_local std::vector<std::uint32_t> pending_stamp, pending_index;
  thread_local std::uint32_t batch = 0;
  if (pending_stamp.size() < snapshot.configuration_count()) {
    pending_stamp.resize(snapshot.configuration_count(), 0);
    pending_index.resize(snapshot.configuration_count(), 0);
  }
  auto next_batch = [&] {
    if (++batch == 0) {
      std::fill(pending_stamp.begin(), pending_stamp.end(), 0);
      batch = 1;
    }
  };
  next_batch();
  thread_local BlockScans block_scans;
  block_scans.Begin(snapshot);

  // `block_sims`: the scan of the block every pending candidate belongs to, or null
  // (EvaluateConfiguration gives the same result either way).
  auto evaluate_pending = [&](const float* block_sims) {
    // One make_heap (linear) rather than a push_heap per candidate: the seeds, scanned while
    // the threshold is still -infinity, give hundreds.
    std::make_heap(pending.begin(), pending.end(), weaker);
    while (!pending.empty()) {
      std::pop_heap(pending.begin(), pending.end(), weaker);
      const Candidate candidate = pending.back();
      pending.pop_back();
      if (candidate.bound < pool.threshold() - kRankTie) {
        pending.clear();
        break;
      }
      // A configuration with runs in several blocks (or several runs in one) is evaluated
      // once, on the first of its runs that reaches its turn.
      const std::uint32_t config = blocks[candidate.block]->configs[candidate.run];
      if (evaluated[config] == epoch) continue;
      evaluated[config] = epoch;
      ++evaluated_count;
      ++counters.configurations_evaluated;
      if (auto result = EvaluateConfiguration(snapshot, query, candidate.block, candidate.run,
                                              block_sims, bound_of_block, block_scans)) {
        pool.Add(*result);
      }
    }
    next_batch();
  };
  // Slot j of block b, whose bound reaches the threshold, makes its configuration a
  // candidate unless it is evaluated already; one candidate per configuration (its best run)
  // waits, however many of its slots pass. The run of a slot is looked up (binary search)
  // only when it becomes its configuration's candidate. (A block holds about a hundred runs,
  // mostly of a slot or a few, and in a library of a few configurations tried in many
  // contexts most of them belong to evaluated ones.)
  auto offer = [&](std::uint32_t b, std::uint32_t j, float bound) {
    const std::uint32_t config = blocks[b]->slot_configs[j];
    if (evaluated[config] == epoch) return;
    const BlockRef& ref = refs[b];
    auto run_of = [&] {
      return static_cast<std::uint32_t>(
          std::upper_bound(ref.offsets + 1, ref.offsets + ref.runs + 1, j) - (ref.offsets + 1));
    };
    if (pending_stamp[config] == batch) {
      Candidate& waiting = pending[pending_index[config]];
      if (bound > waiting.bound) waiting = {bound, b, run_of()};
      return;
    }
    pending_stamp[config] = batch;
    pending_index[config] = static_cast<std::uint32_t>(pending.size());
    pending.push_back({bound, b, run_of()});
  };
  // The seeds are scanned while the threshold is still -infinity, so every slot of theirs is a
  // candidate (thousands with 16 seeds): they wait as slots, not configurations, and only
  // those popped best first before the threshold passes them cost a look at the per-
  // configuration arrays and a run search.
  // (With few configurations the per-configuration arrays stay in cache, and most seed slots
  // belong to a handful of configurations: they are offered as configurations.)
  const bool slots_wait = snapshot.configuration_count() > kFewConfigurations;
  thread_local std::vector<std::uint64_t> seed_slots;  // SeedKey(bound, index in seed_places)
  thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> seed_places;  // block, slot
  seed_slots.clear();  // (evaluate_seeds empties them; this covers a query left by a throw)
  seed_places.clear();
  auto SeedSlot = [&](std::uint64_t key) {
    const auto& [block, slot] =
        seed_places[0xFFFFFFFFu - static_cast<std::uint32_t>(key & 0xFFFFFFFFu)];
    return Candidate{SeedBound(key), block, slot};
  };
  auto evaluate_seeds = [&] {
    if (!slots_wait) {
      evaluate_pending(nullptr);
      return;
    }
    // Best first. The slots with a bound of at least 0.9 of the best come first, in a heap of
    // their own: the threshold passes the rest after a few dozen slots on near queries, so the
    // others are ordered only when it does not (the order is the same either way).
    std::uint64_t best_key = 0;
    for (std::uint64_t key : seed_slots) best_key = std::max(best_key, key);
    const std::uint64_t pivot = SeedKey(0.9f * SeedBound(best_key), 0xFFFFFFFFu);
    auto begin = seed_slots.begin();
    auto end = std::partition(begin, seed_slots.end(), [pivot](std::uint64_t key) {
      return key >= pivot;
    });
    const auto strong_end = end;  // pops leave the spent slots in [begin, strong_end)
    bool rest_ordered = false;
    std::make_heap(begin, end);
    while (true) {
      if (begin == end) {
        if (rest_ordered || strong_end == seed_slots.end()) break;
        rest_ordered = true;  // the rest, once the strong ones are spent
        begin = strong_end;
        end = seed_slots.end();
        std::make_heap(begin, end);
      }
      std::pop_heap(begin, end);
      --end;
      const Candidate candidate = SeedSlot(*end);
      if (candidate.bound < pool.threshold() - kRankTie) break;
      const Block& block = *blocks[candidate.block];
      const std::uint32_t config = block.slot_configs[candidate.run];
      if (evaluated[config] == epoch) continue;
      evaluated[config] = epoch;
      ++evaluated_count;
      ++counters.configurations_evaluated;
      const BlockRef& ref = refs[candidate.block];
      const auto run = static_cast<std::uint32_t>(
          std::upper_bound(ref.offsets + 1, ref.offsets + ref.runs + 1, candidate.run) -
          (ref.offsets + 1));
      if (auto result = EvaluateConfiguration(snapshot, query, candidate.block, run, nullptr,
                                              bound_of_block, block_scans)) {
        pool.Add(*result);
      }
    }
    seed_slots.clear();
    seed_places.clear();
  };
  // Per configuration, for scan()'s offers by configuration: its best bound and slot in the
  // current block (valid where best_stamp[c] == block_stamp), and the configurations seen.
  thread_local std::vector<std::uint32_t> best_stamp, best_slot, touched;
  thread_local std::vector<float> best_bound;
  thread_local std::uint32_t block_stamp = 0;
  if (!slots_wait && best_stamp.size() < snapshot.configuration_count()) {
    best_stamp.resize(snapshot.configuration_count(), 0);
    best_slot.resize(snapshot.configuration_count(), 0);
    best_bound.resize(snapshot.configuration_count(), 0);
  }
  // Scans one block: fp32 Sim_e of every slot (Sim <= Sim^State prunes the block), then the
  // product bound per slot, then per configuration the exact phase when its bound can reach
  // the threshold. With `lanes` (pruning), lanes whose bound is below the cut are not read.
  // With `defer` (the seeds) the block's candidate slots wait in seed_slots.
  auto scan = [&](std::uint32_t b, const LaneSet* lanes, bool defer = false) {
    const BlockRef& ref = refs[b];
    if (!query.all_admitted && !(ref.setup_bits & query.admitted_bits)) {
      ++counters.blocks_skipped;
      return;
    }
    const float* lane_bounds = nullptr;
    float cut = 0.0f;
    if (lanes != nullptr) {
      cut = lane_cut();
      if (lanes->max < cut) {
        ++counters.blocks_skipped;
        return;
      }
      lane_bounds = lanes->bounds.data();
      for (std::uint32_t l = 0; l < ref.capacity / kLane; ++l) {
        ++(lane_bounds[l] < cut ? counters.lanes_skipped : counters.lanes_scanned);
      }
    }
    ++counters.blocks_scanned;
    if (sims.size() < ref.capacity) {
      sims.resize(ref.capacity);
      products.resize(ref.capacity);
    }
    // Most blocks hold no configuration that can reach the threshold: the block's maximum,
    // computed by the scan, decides.
    // (A seed of the full scan is scanned into block_scans, where the exact phase looks for
    // its blocks' scans: the same values.)
    float block_bound;
    const float* block_sims = sims.data();
    if (defer && lanes == nullptr) {
      block_sims = block_scans.Get(snapshot, query, b, &block_bound);
    } else {
      block_bound = ScanBlock(ref, *blocks[b], query, sims.data(), lane_bounds, cut);
    }
    if (block_bound + kScanSlack < pool.threshold() - kRankTie) return;
    // Then the product bound per slot (Sim <= (Sim_e + slack) * (Sim^Task_e + slack) of some
    // slot), first for the block, then per configuration.
    if (TaskScan(ref, query, block_sims, products.data(), lane_bounds, cut) <
        pool.threshold() - kRankTie) {
      return;
    }
    // Candidates slot by slot: only lanes holding a slot at or above the cut are looked at,
    // and in them only slots at or above it.
    const float* product = products.data();
    const std::uint32_t size = blocks[b]->size;
    const float slot_cut = std::nextafter(static_cast<float>(pool.threshold() - kRankTie),
                                          -std::numeric_limits<float>::infinity());
    // Without slots_wait (a library of few configurations), each configuration's best slot of
    // the block (the first of the highest bound) is offered once after the block's slots,
    // which is what offering them one by one leaves waiting: one offer per configuration of the
    // block instead of one per slot (a seed block's 128 slots of about ten configurations).
    const bool by_configuration = !slots_wait;
    if (by_configuration) {
      if (++block_stamp == 0) {
        std::fill(best_stamp.begin(), best_stamp.end(), 0);
        block_stamp = 1;
      }
      touched.clear();
    }
    const std::uint32_t* slot_configs = blocks[b]->slot_configs.data();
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
            touched.push_back(config);
          } else if (bound > best_bound[config]) {
            best_bound[config] = bound;
            best_slot[config] = j;
          }
        } else if (defer) {
          seed_slots.push_back(SeedKey(bound, seed_places.size()));
          seed_places.emplace_back(b, j);
        } else {
          offer(b, j, bound);
        }
      }
    }
    if (by_configuration) {
      for (std::uint32_t config : touched) offer(b, best_slot[config], best_bound[config]);
    }
    if (!defer) evaluate_pending(block_sims);
  };

  // Bounds in two levels: one per group of kBoxGroup blocks (Snapshot::group_boxes), and the
  // blocks' own only in the groups that need them (`expand`). The seeds: the seed_limit most
  // promising blocks (the highest bounds), scanned first so that the threshold is near its
  // final value before the other blocks are scanned (their candidates, their lanes) or
  // skipped. (Which blocks are seeds changes the work, never the answer.)
  const auto count = static_cast<std::uint32_t>(blocks.size());
  const std::size_t groups = snapshot.group_count();
  const std::size_t group_steps = (groups + kBoxGroup - 1) / kBoxGroup;
  thread_local std::vector<float> group_bounds, bounds;
  thread_local std::vector<std::uint8_t> expanded;
  group_bounds.resize(group_steps * kBoxGroup);
  bounds.resize(groups * kBoxGroup);
  expanded.assign(groups, 0);
  BoxUpperBounds(snapshot.group_boxes().data(), group_steps, features, query,
                 group_bounds.data());
  // An upper bound of every evaluation's Sim_e (the best group's box), for settle_by_task.
  // (Locals the lambdas below capture by reference stay in memory: loops run on copies.)
  float best_group = 0;
  for (std::size_t g = 0; g < groups; ++g) best_group = std::max(best_group, group_bounds[g]);
  const double state_bound = std::min(static_cast<double>(best_group), 1.0 + kScanSlack);
  auto expand = [&](std::size_t g) {
    if (expanded[g]) return;
    expanded[g] = 1;
    BoxUpperBounds(snapshot.boxes().data() + g * 3 * features * kBoxGroup, 1, features, query,
                   bounds.data() + g * kBoxGroup);
  };
  bound_of_block = [&](std::uint32_t b) {
    expand(b / kBoxGroup);
    // A seed's bound is NaN (visited): its group's bound bounds it as well.
    const float bound = bounds[b];
    return std::isnan(bound) ? group_bounds[b / kBoxGroup] : bound;
  };
  // (Without a state feature every box bound is 1: nothing to prune.)
  const bool prune = options.block_pruning && !query.state_features.empty() &&
                     count >= options.min_blocks_to_prune_per_feature * query.state_features.size();
  // Four seeds; for the pruned scan of a library of many configurations two per queried state
  // feature, up to 16: the more dimensions, the more blocks the boxes cannot tell apart, and
  // the lower the k-th Sim of a few blocks' candidates (near queries at 1M evaluations with 8
  // features: 4 seeds left T at 0.88-0.93 against a final 0.98, and the scan after them
  // evaluated 21-93 configurations; 16 seeds, 11-29). A full scan or a library of few
  // configurations (settled by their task boxes) gains nothing from more.
  constexpr std::size_t kMaxSeeds = 16;
  const std::size_t seed_limit =
      prune && snapshot.configuration_count() > kFewConfigurations
          ? std::clamp<std::size_t>(2 * query.state_features.size(), 4, kMaxSeeds)
          : 4;
  std::uint32_t seeds[kMaxSeeds];
  std::size_t seed_count = 0;
  {
    // Groups best first (a heap of their bounds) until no group left can hold a block above
    // the weakest seed: the seeds are then the seed_limit best blocks of the snapshot.
    thread_local std::vector<std::pair<float, std::uint32_t>> heap;
    heap.clear();
    for (std::size_t g = 0; g < groups; ++g) {
      heap.emplace_back(group_bounds[g], static_cast<std::uint32_t>(groups - 1 - g));
    }
    std::make_heap(heap.begin(), heap.end());  // highest bound, then lowest group index
    while (!heap.empty()) {
      if (seed_count == seed_limit && !(heap.front().first > bounds[seeds[seed_limit - 1]])) break;
      std::pop_heap(heap.begin(), heap.end());
      const std::size_t g = groups - 1 - heap.back().second;
      heap.pop_back();
      expand(g);
      for (auto b = static_cast<std::uint32_t>(g * kBoxGroup);
           b < std::min<std::size_t>(count, (g + 1) * kBoxGroup); ++b) {
        std::size_t at = seed_count;
        while (at > 0 && bounds[b] > bounds[seeds[at - 1]]) --at;
        if (at >= seed_limit) continue;
        if (seed_count < seed_limit) ++seed_count;
        for (std::size_t i = seed_count - 1; i > at; --i) seeds[i] = seeds[i - 1];
        seeds[at] = b;
      }
    }
  }
  // A library of few configurations: once the seeds have set the threshold, every
  // configuration whose task box cannot reach it is settled (Sim = Sim^State * Sim^Task, both
  // in [0, 1], with Sim^Task bounded by Snapshot::TaskUpperBound and Sim^State by the best
  // block box, `state_bound`), so that the scan ends as soon as the others are evaluated. (A
  // robot's own library: a few gaits tried in a thousand contexts each, told apart by the
  // velocities they walk at.)
  auto settle_by_task = [&] {
    if (snapshot.configuration_count() > kFewConfigurations) return;
    // (Without a threshold yet, -infinity: only those without any (admitted) evaluation,
    // which are never candidates.)
    const double cut = pool.threshold() - kRankTie;
    for (std::uint32_t c = 0; c < snapshot.configuration_count(); ++c) {
      if (evaluated[c] == epoch) continue;
      const double task_bound = snapshot.TaskUpperBound(c, query);  // -inf: no evaluation
      if ((!query.all_admitted && !(snapshot.ConfigSetupBits(c) & query.admitted_bits)) ||
          task_bound == -std::numeric_limits<double>::infinity() ||
          state_bound * (std::max(task_bound, 0.0) + kTaskBoundSlack) < cut) {
        evaluated[c] = epoch;
        ++evaluated_count;
      }
    }
  };
  if (!prune) {
    // Every block is read: the seeds, then the others in memory order.
    for (std::size_t i = 0; i < seed_count; ++i) scan(seeds[i], nullptr, /*defer=*/true);
    evaluate_seeds();
    settle_by_task();
    for (std::uint32_t b = 0; b < count; ++b) {
      if (b + kPrefetchDistance < count) {
        PrefetchBlock(refs[b + kPrefetchDistance], query);
      }
      if (std::find(seeds, seeds + seed_count, b) != seeds + seed_count) continue;
      if (all_evaluated()) break;
      scan(b, nullptr);
    }
  } else {
    LaneSet ring[2];
    for (std::size_t i = 0; i < seed_count; ++i) {
      lanes_of(seeds[i], ring[0]);
      scan(seeds[i], &ring[0], /*defer=*/true);
    }
    // A scanned seed is not visited again, even while the threshold is still -infinity (fewer
    // than k survivors so far): its bound becomes NaN, which no comparison admits.
    for (std::size_t i = 0; i < seed_count; ++i) {
      bounds[seeds[i]] = std::numeric_limits<float>::quiet_NaN();
    }
    // The seeds' candidates, best first: their threshold decides which blocks are listed.
    evaluate_seeds();
    settle_by_task();
    auto reachable = [&](std::uint32_t b) {
      return bounds[b] >= pool.threshold() - kRankTie;
    };
    // The blocks reachable at the seeds' threshold, in order (the threshold only rises, so
    // each is checked again before its scan). They are scattered, so the scan runs a two-stage
    // prefetch: the lane boxes kBoxAhead blocks ahead, then the next block's lane bounds and
    // the state and task lines of its lanes that pass, while the current one is scanned.
    // (In float, rounded down: a block listed here is still checked in double before its
    // scan; NaN, the seeds, fails the compare. A group below the cut skips its 16 blocks.)
    thread_local std::vector<std::uint32_t> list;
    list.clear();
    const float list_cut = std::nextafter(static_cast<float>(pool.threshold() - kRankTie),
                                          -std::numeric_limits<float>::infinity());
    {
      list.resize(count);  // at most every block; written through a pointer, then cut
      std::uint32_t* out = list.data();
      std::size_t listed = 0;
      const float* group_bound = group_bounds.data();
      for (std::size_t g = 0; g < groups; ++g) {
        if (!(group_bound[g] >= list_cut)) continue;
        expand(g);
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
    const float floor_bound = static_cast<float>(std::max(pool.threshold() - kRankTie, -1.0));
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
    double prepared_cut = pool.threshold() - kRankTie;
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
      auto evaluate_best = [&] {
        std::size_t best = 0;
        for (std::size_t i = 1; i < pending.size(); ++i) {
          if (weaker(pending[best], pending[i])) best = i;
        }
        const Candidate candidate = pending[best];
        const Candidate& last = pending.back();
        pending_index[blocks[last.block]->configs[last.run]] = static_cast<std::uint32_t>(best);
        pending[best] = last;
        pending.pop_back();
        if (candidate.bound < pool.threshold() - kRankTie) {  // nor can any other pending one
          pending.clear();
          next_batch();
          return;
        }
        const std::uint32_t config = blocks[candidate.block]->configs[candidate.run];
        evaluated[config] = epoch;  // (it waited, so it was not evaluated; no longer pending)
        ++evaluated_count;
        ++counters.configurations_evaluated;
        if (auto result = EvaluateConfiguration(snapshot, query, candidate.block, candidate.run,
                                                nullptr, bound_of_block, block_scans)) {
          pool.Add(*result);
        }
      };
      for (std::size_t i = 0; i < std::min(list.size(), kCellsAhead); ++i) {
        cells.Prefetch(refs[list[i]]);
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        if (all_evaluated() ||
            (!reachable(list[i]) && rest[list_band[i]] < pool.threshold() - kRankTie)) {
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
        const float slot_cut = std::nextafter(static_cast<float>(pool.threshold() - kRankTie),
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
          offer(b, c.slot, std::min(bound, c.bound));
        }
        while (pending.size() > kCellBacklog) evaluate_best();
        // The tables were made for the threshold of their time; once it has risen enough,
        // tables for the new one let fewer slots through.
        const double cut = pool.threshold() - kRankTie;
        if (1 - cut < 0.8 * (1 - prepared_cut)) {
          cells.Prepare(query, snapshot.normalized(), features, cut);
          prepared_cut = cut;
        }
      }
      // The candidates still waiting, best bound first (those below the threshold never).
      evaluate_pending(nullptr);
    } else {
      constexpr std::size_t kBoxAhead = 4;
      for (std::size_t i = 0; i < std::min(list.size(), kBoxAhead); ++i) {
        PrefetchLaneBoxes(refs[list[i]], query, features);
      }
      if (!list.empty()) lanes_of(list[0], ring[0]);
      for (std::size_t i = 0; i < list.size(); ++i) {
        // When no block of this band or a later one can reach the threshold, the scan ends.
        if (all_evaluated() ||
            (!reachable(list[i]) && rest[list_band[i]] < pool.threshold() - kRankTie)) {
          counters.blocks_skipped += list.size() - i;
          break;
        }
        if (i + kBoxAhead < list.size() && reachable(list[i + kBoxAhead])) {
          PrefetchLaneBoxes(refs[list[i + kBoxAhead]], query, features);
        }
        if (i + 1 < list.size() && reachable(list[i + 1])) {
          LaneSet& next = ring[(i + 1) % 2];
          lanes_of(list[i + 1], next);
          PrefetchLanes(refs[list[i + 1]], query, next.bounds.data(), lane_cut());
        }
        if (reachable(list[i])) {
          scan(list[i], &ring[i % 2]);
        } else {
          ++counters.blocks_skipped;
        }
      }
    }
  }

  return BuildAnswer(snapshot, query, pool.Take());
}

}  // namespace bblib::query
