// Query engine benchmark (issue 3, docs/performance.md "Query engine"). In one run, per synthetic
// library (10k, 100k, 1M evaluations; 4M with --large; 4 evaluations per configuration, 4 and 8
// state features, 10 performance features) it measures and prints:
//   - a STREAM-like read-bandwidth baseline (a sum over 512 MiB) and the bytes the scan must
//     read (every evaluation's state values, fp32): the bandwidth floor;
//   - a naive reference (objects, nested vectors, double, no pruning) on the same data;
//   - the engine's full scan (block pruning off): median ms per query, effective GB/s, ratio to
//     the floor and to naive; and the engine with block pruning, on random queries and on
//     queries near stored contexts, checking that the top-k equals the full scan's.
// Usage: query_bench [--large] [--queries N] [--sizes 10000,100000] [--features 4|8]
// Environment: BENCH_DEBUG=1 prints per-query counts and any top-k mismatch to stderr;
// BENCH_PROFILE=1 runs only the full-scan queries (for perf record) and prints nothing;
// BENCH_PROFILE=near only the pruned queries near stored contexts.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "query/engine.h"

namespace bblib {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// STREAM-like read bandwidth: a vectorizable sum over an array far larger than the caches.
double ReadBandwidthGBs() {
  const std::size_t n = std::size_t{128} << 20;  // 128 Mi floats = 512 MiB
  std::vector<float> data(n, 1.0f);
  std::vector<double> rates;
  for (int run = 0; run < 7; ++run) {
    auto start = Clock::now();
    float acc[16] = {};
    for (std::size_t i = 0; i < n; i += 16) {
      for (int j = 0; j < 16; ++j) acc[j] += data[i + static_cast<std::size_t>(j)];
    }
    float sum = 0;
    for (float a : acc) sum += a;
    benchmark::DoNotOptimize(sum);
    rates.push_back(static_cast<double>(n * sizeof(float)) / Seconds(start, Clock::now()) / 1e9);
  }
  return Median(rates);
}

Schema BenchSchema(int state_features) {
  Schema schema = ReferenceHexapodSchema();
  for (int f = 4; f < state_features; ++f) {
    schema.state.push_back({"extra_" + std::to_string(f), "1", 0, 1, 0.05, 1, {}});
  }
  return schema;
}

struct Library {
  Schema schema;
  std::vector<ConfigurationSpec> configurations;
  std::vector<Behavior> behaviors;
  std::vector<EvaluationRecord> evaluations;
};

// Configurations with 4 evaluations each in a neighbourhood of a random context (a
// configuration tried along a stretch of terrain), 10% of them real, the rest sim.
Library MakeLibrary(std::size_t evaluations, int state_features, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Library lib;
  lib.schema = BenchSchema(state_features);
  Behavior pattern;
  pattern.name = "pattern";
  pattern.parameters = {{"walking_speed.SpeedX", 50}, {"posture.BodyHeight", 0.25}};
  lib.behaviors.push_back(pattern);
  const std::size_t configs = evaluations / 4;
  lib.configurations.reserve(configs);
  lib.evaluations.reserve(configs * 4);
  std::uniform_real_distribution<double> unit(0, 1);
  for (std::size_t c = 0; c < configs; ++c) {
    ConfigurationSpec spec;
    spec.name = "c" + std::to_string(c);
    spec.behaviors = {{"pattern", 1}};
    lib.configurations.push_back(spec);
    std::vector<int> center;
    for (const auto& f : lib.schema.state) {
      center.push_back(static_cast<int>(rng() % static_cast<std::uint64_t>(f.MaxBin() + 1)));
    }
    for (int e = 0; e < 4; ++e) {
      EvaluationRecord record;
      record.configuration = spec.name;
      record.setup = rng() % 10 == 0 ? "real" : "sim";
      for (std::size_t f = 0; f < center.size(); ++f) {
        int bin = center[f] + (e == 0 ? 0 : static_cast<int>(rng() % 3) - 1);
        record.context.bins.push_back(std::clamp(bin, 0, lib.schema.state[f].MaxBin()));
      }
      bool duplicate = false;  // one evaluation per (configuration, context, setup)
      for (std::size_t k = lib.evaluations.size() - static_cast<std::size_t>(e); k < lib.evaluations.size(); ++k) {
        duplicate = duplicate || (lib.evaluations[k].context == record.context &&
                                  lib.evaluations[k].setup == record.setup);
      }
      if (duplicate) record.setup = record.setup == "sim" ? "sim:ode" : "real:lab";
      record.stats.n = 1 + static_cast<std::int64_t>(rng() % 40);
      record.stats.failures = rng() % 8 == 0 ? record.stats.n / 2 : 0;
      for (const auto& p : lib.schema.performance) {
        double mean = p.min + (p.max - p.min) * unit(rng);
        record.stats.features.push_back(
            FeatureStats::FromAggregate(record.stats.n, mean, 0.05 * (p.max - p.min), 1.0));
      }
      lib.evaluations.push_back(std::move(record));
    }
  }
  return lib;
}

// A library of few configurations tried in many contexts (a robot's own library, and the one
// http_bench serves): `configurations` configurations with evaluations / configurations
// distinct random contexts each; configuration k walks at about -150 + 30 k mm/s.
Library MakeWideLibrary(std::size_t evaluations, int configurations, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Library lib;
  lib.schema = BenchSchema(4);
  Behavior pattern;
  pattern.name = "pattern";
  pattern.parameters = {{"walking_speed.SpeedX", 50}, {"posture.BodyHeight", 0.25}};
  lib.behaviors.push_back(pattern);
  std::uniform_real_distribution<double> unit(0, 1);
  const std::size_t per = evaluations / static_cast<std::size_t>(configurations);
  double contexts = 1;
  for (const auto& f : lib.schema.state) contexts *= f.MaxBin() + 1;
  if (static_cast<double>(per) > contexts / 2) {  // distinct contexts get slow to draw past that
    std::fprintf(stderr, "--wide: at most %.0f evaluations per configuration (%.0f contexts)\n",
                 contexts / 2, contexts);
    std::exit(2);
  }
  for (int c = 0; c < configurations; ++c) {
    ConfigurationSpec spec;
    spec.name = "w" + std::to_string(c);
    spec.behaviors = {{"pattern", 1}};
    lib.configurations.push_back(spec);
    std::set<std::vector<int>> seen;
    while (seen.size() < per) {
      EvaluationRecord record;
      record.configuration = spec.name;
      record.setup = rng() % 10 == 0 ? "real" : "sim";
      for (const auto& f : lib.schema.state) {
        record.context.bins.push_back(
            static_cast<int>(rng() % static_cast<std::uint64_t>(f.MaxBin() + 1)));
      }
      if (!seen.insert(record.context.bins).second) continue;
      record.stats.n = 1 + static_cast<std::int64_t>(rng() % 40);
      record.stats.failures = rng() % 8 == 0 ? record.stats.n / 2 : 0;
      for (std::size_t j = 0; j < lib.schema.performance.size(); ++j) {
        const auto& p = lib.schema.performance[j];
        double mean = j == 0 ? -150.0 + 30.0 * c + 10 * unit(rng)
                             : p.min + (p.max - p.min) * unit(rng);
        record.stats.features.push_back(
            FeatureStats::FromAggregate(record.stats.n, mean, 0.05 * (p.max - p.min), 1.0));
      }
      lib.evaluations.push_back(std::move(record));
    }
  }
  return lib;
}

// The naive reference: objects, nested vectors, double, every evaluation and configuration.
struct NaiveEvaluation {
  std::vector<double> state;  // raw bin centers
  std::vector<double> means;
  std::int64_t n = 0, failures = 0;
  std::string setup;
};
struct NaiveConfiguration {
  std::string name;
  std::vector<NaiveEvaluation> evaluations;
};
struct NaiveResult {
  std::string name;
  double sim = 0, state = 0;
};

std::vector<NaiveConfiguration> MakeNaive(const Library& lib) {
  std::vector<NaiveConfiguration> out(lib.configurations.size());
  for (std::size_t c = 0; c < out.size(); ++c) out[c].name = lib.configurations[c].name;
  for (const auto& e : lib.evaluations) {
    std::size_t c = std::stoul(e.configuration.substr(1));
    NaiveEvaluation ne;
    for (std::size_t f = 0; f < lib.schema.state.size(); ++f) ne.state.push_back(e.context.Value(lib.schema, f));
    for (const auto& s : e.stats.features) ne.means.push_back(s.mean);
    ne.n = e.stats.n;
    ne.failures = e.stats.failures;
    ne.setup = e.setup;
    out[c].evaluations.push_back(ne);
  }
  return out;
}

std::vector<NaiveResult> NaiveRetrieve(const std::vector<NaiveConfiguration>& configs,
                                       const Schema& schema, const QueryRequest& q) {
  std::vector<NaiveResult> results;
  double sw = 0, tw = 0;
  for (const auto& t : q.state) sw += t.weight;
  for (const auto& t : q.task) tw += t.weight;
  for (const auto& config : configs) {
    // Sim^State = max Sim_e; e_max among the ties (1e-6) by n, then context, then setup.
    std::vector<double> sims;
    double best = -1;
    for (const auto& e : config.evaluations) {
      double sum = 0;
      for (const auto& t : q.state) {
        const auto& f = schema.state[t.feature];
        double d = f.Normalize(t.value) - f.Normalize(e.state[t.feature]);
        sum += t.weight * d * d;
      }
      sims.push_back(1 - sum / sw);
      best = std::max(best, sims.back());
    }
    const NaiveEvaluation* e_max = nullptr;
    for (std::size_t i = 0; i < config.evaluations.size(); ++i) {
      const NaiveEvaluation& e = config.evaluations[i];
      if (sims[i] < best - 1e-6) continue;
      if (!e_max || e.n > e_max->n ||
          (e.n == e_max->n && (e.state < e_max->state ||
                               (e.state == e_max->state && e.setup < e_max->setup)))) {
        e_max = &e;
      }
    }
    double tsum = 0;
    for (const auto& t : q.task) {
      const auto& f = schema.performance[t.feature];
      double d = f.Normalize(*t.value) - f.Normalize(e_max->means[t.feature]);
      tsum += t.weight * d * d;
    }
    double sim = best * (1 - tsum / tw);
    if (static_cast<double>(e_max->failures) / static_cast<double>(e_max->n) > q.max_failure_rate) continue;
    results.push_back({config.name, sim, best});
  }
  std::size_t k = std::min(results.size(), static_cast<std::size_t>(q.k));
  std::partial_sort(results.begin(), results.begin() + static_cast<std::ptrdiff_t>(k), results.end(),
                    [](const NaiveResult& a, const NaiveResult& b) { return a.sim > b.sim; });
  results.resize(k);
  return results;
}

QueryRequest RandomQuery(const Schema& schema, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  QueryRequest q;
  for (std::size_t f = 0; f < schema.state.size(); ++f) {
    const auto& s = schema.state[f];
    q.state.push_back({f, s.min + (s.max - s.min) * unit(rng), 0.5 + unit(rng)});
  }
  for (std::size_t j : {0u, 1u, 2u}) {  // velocity x, y, turn rate
    const auto& p = schema.performance[j];
    q.task.push_back({j, p.min + (p.max - p.min) * unit(rng), 0.5 + unit(rng)});
  }
  q.prefer_real = false;
  return q;
}

// A query at a stored evaluation's context (within a third of a step) asking for its means.
QueryRequest NearQuery(const Library& lib, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const EvaluationRecord& e = lib.evaluations[rng() % lib.evaluations.size()];
  QueryRequest q = RandomQuery(lib.schema, rng);
  for (auto& t : q.state) {
    t.value = e.context.Value(lib.schema, t.feature) + jitter(rng) * lib.schema.state[t.feature].step;
  }
  for (auto& t : q.task) t.value = e.stats.features[t.feature].mean;
  return q;
}

// Median ms per query over `queries`, each repeated enough to be timed.
template <typename F>
double MedianMs(const std::vector<QueryRequest>& queries, std::size_t evaluations, F&& run) {
  int reps = static_cast<int>(std::max<std::size_t>(1, 200000 / std::max<std::size_t>(1, evaluations)));
  std::vector<double> times;
  for (const auto& q : queries) {
    auto start = Clock::now();
    for (int r = 0; r < reps; ++r) run(q);
    times.push_back(Seconds(start, Clock::now()) * 1e3 / reps);
  }
  return Median(times);
}

// Full and pruned on the same query, alternated five times so that both see the same load of
// this shared machine: the medians of each and the median over queries of their ratio. Each
// side runs at least kPairReps times in a row per round: a pruned query timed once right after
// a full scan (which streams the whole snapshot through the caches) measures cold caches only,
// while a server answers a stream of pruned queries; the first of the run is still cold.
constexpr std::size_t kPairReps = 8;
struct PairTimes {
  double a_ms = 0, b_ms = 0, ratio = 0;
};
template <typename A, typename B>
PairTimes MedianPair(const std::vector<QueryRequest>& queries, std::size_t evaluations, A&& a,
                     B&& b) {
  int reps = static_cast<int>(
      std::max<std::size_t>(kPairReps, 200000 / std::max<std::size_t>(1, evaluations)));
  std::vector<double> ta, tb, ratios;
  for (const auto& q : queries) {
    std::vector<double> ra, rb;
    for (int round = 0; round < 5; ++round) {
      auto start = Clock::now();
      for (int r = 0; r < reps; ++r) a(q);
      auto mid = Clock::now();
      for (int r = 0; r < reps; ++r) b(q);
      ra.push_back(Seconds(start, mid) * 1e3 / reps);
      rb.push_back(Seconds(mid, Clock::now()) * 1e3 / reps);
    }
    ta.push_back(Median(ra));
    tb.push_back(Median(rb));
    ratios.push_back(ta.back() / tb.back());
  }
  return {Median(ta), Median(tb), Median(ratios)};
}

// Mean ms per query over `rounds` passes through `queries`, each query once per pass: a stream
// of different queries, as a server answers them (no repeat of one query keeps its blocks in
// the caches for it).
template <typename F>
double StreamMs(const std::vector<QueryRequest>& queries, int rounds, F&& run) {
  auto start = Clock::now();
  for (int r = 0; r < rounds; ++r) {
    for (const auto& q : queries) run(q);
  }
  return Seconds(start, Clock::now()) * 1e3 / static_cast<double>(rounds * queries.size());
}

bool SameTopK(const Answer& a, const Answer& b) {
  if (a.candidates.size() != b.candidates.size()) return false;
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    if (a.candidates[i].configuration != b.candidates[i].configuration ||
        a.candidates[i].similarity != b.candidates[i].similarity) {
      return false;
    }
  }
  return true;
}

void RunSize(std::size_t evaluations, int state_features, int query_count) {
  auto t0 = Clock::now();
  Library lib = MakeLibrary(evaluations, state_features, 42 + evaluations + static_cast<std::size_t>(state_features));
  std::vector<NaiveConfiguration> naive = MakeNaive(lib);
  auto built = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  if (!built.ok()) {
    std::fprintf(stderr, "build failed: %s\n", built.status().ToString().c_str());
    std::exit(1);
  }
  std::shared_ptr<const query::Snapshot> snapshot = *built;
  double build_s = Seconds(t0, Clock::now());

  std::mt19937_64 rng(7);
  std::vector<QueryRequest> random_queries, near_queries;
  for (int i = 0; i < query_count; ++i) random_queries.push_back(RandomQuery(lib.schema, rng));
  for (int i = 0; i < query_count; ++i) near_queries.push_back(NearQuery(lib, rng));

  // The floor: every evaluation's state values once, at the bandwidth measured now (the
  // machine is shared: a baseline per library keeps the ratio honest).
  const double bandwidth = ReadBandwidthGBs();
  const double floor_bytes = static_cast<double>(evaluations) * state_features * sizeof(float);
  const double floor_ms = floor_bytes / (bandwidth * 1e9) * 1e3;

  query::RetrieveOptions full, pruned, lanes;
  full.block_pruning = false;
  lanes.cell_filter = false;  // the pruned scan without cell codes (session 5's)
  if (const char* min_blocks = std::getenv("BENCH_MIN_BLOCKS")) {
    pruned.min_blocks_to_prune_per_feature = std::strtoull(min_blocks, nullptr, 10);
    lanes.min_blocks_to_prune_per_feature = pruned.min_blocks_to_prune_per_feature;
  }
  auto engine = [&](const query::RetrieveOptions& options) {
    return [&snapshot, options](const QueryRequest& q) {
      auto answer = query::Retrieve(*snapshot, q, options);
      benchmark::DoNotOptimize(answer);
    };
  };
  if (const char* profile = std::getenv("BENCH_PROFILE")) {  // one kind of query, for a profiler
    const bool near = std::string(profile) == "near";
    for (int r = 0; r < (near ? 2000 : 200); ++r) {
      for (const auto& q : near ? near_queries : random_queries) engine(near ? pruned : full)(q);
    }
    return;
  }
  double full_ms = MedianMs(random_queries, evaluations, engine(full));
  double pruned_ms = MedianMs(random_queries, evaluations, engine(pruned));
  const PairTimes near = MedianPair(near_queries, evaluations, engine(full), engine(pruned));
  double near_full_ms = near.a_ms;
  double near_pruned_ms = near.b_ms;
  // The same near queries pruned with and without the cell filter, paired likewise.
  const PairTimes cells = MedianPair(near_queries, evaluations, engine(lanes), engine(pruned));
  // And as a stream of kStreamQueries other near queries, each once per pass (more than the
  // caches hold the blocks of), full and pruned passes alternated 3 times (the first pruned
  // queries of a pass follow a full scan's pass, which flushed the caches).
  constexpr int kStreamQueries = 100;
  std::vector<QueryRequest> stream_queries;
  std::mt19937_64 stream_rng(11);
  for (int i = 0; i < kStreamQueries; ++i) stream_queries.push_back(NearQuery(lib, stream_rng));
  std::vector<double> stream_full, stream_pruned;
  for (int i = 0; i < 3; ++i) {
    stream_full.push_back(StreamMs(stream_queries, 1, engine(full)));
    stream_pruned.push_back(StreamMs(stream_queries, 1, engine(pruned)));
  }
  const double stream_ratio = Median(stream_full) / Median(stream_pruned);
  std::vector<QueryRequest> naive_queries(random_queries.begin(),
                                          random_queries.begin() + std::min(query_count, 7));
  double naive_ms = MedianMs(naive_queries, evaluations, [&](const QueryRequest& q) {
    auto results = NaiveRetrieve(naive, lib.schema, q);
    benchmark::DoNotOptimize(results);
  });

  // Checks: pruned top-k equals the full scan's; the naive top-k names equal the engine's.
  int same_pruned = 0, same_naive = 0;
  std::size_t skipped = 0, blocks = 0;
  for (const auto* set : {&random_queries, &near_queries, &stream_queries}) {
    for (const auto& q : *set) {
      query::RetrieveStats stats;
      auto a = query::Retrieve(*snapshot, q, full);
      auto b = query::Retrieve(*snapshot, q, pruned, &stats);
      auto c = query::Retrieve(*snapshot, q, lanes);
      same_pruned += SameTopK(*a, *b) && SameTopK(*a, *c) ? 1 : 0;
      if (std::getenv("BENCH_DEBUG") && set != &stream_queries) {
        query::RetrieveStats fs;
        (void)query::Retrieve(*snapshot, q, full, &fs);
        std::fprintf(stderr, "%s: evaluated full %zu pruned %zu of %zu configs; blocks %zu of %zu, "
                     "lanes %zu of %zu; cell blocks %zu, slots passed %zu; kth sim %.4f best %.4f\n",
                     set == &near_queries ? "near" : "random",
                     fs.configurations_evaluated, stats.configurations_evaluated, lib.configurations.size(),
                     stats.blocks_scanned, stats.blocks_scanned + stats.blocks_skipped,
                     stats.lanes_scanned, stats.lanes_scanned + stats.lanes_skipped,
                     stats.cell_blocks, stats.cell_candidates, a->candidates.empty() ? 0.0 : a->candidates.back().similarity,
                     a->candidates.empty() ? 0.0 : a->candidates.front().similarity);
      }
      if (set == &near_queries) {
        skipped += stats.blocks_skipped;
        blocks += stats.blocks_scanned + stats.blocks_skipped;
      }
    }
  }
  for (const auto& q : naive_queries) {
    auto a = query::Retrieve(*snapshot, q, full);
    auto n = NaiveRetrieve(naive, lib.schema, q);
    bool same = n.size() == a->candidates.size();
    for (std::size_t i = 0; same && i < n.size(); ++i) {
      same = n[i].name == a->candidates[i].configuration &&
             std::fabs(n[i].sim - a->candidates[i].similarity) < 1e-9;
    }
    same_naive += same ? 1 : 0;
    if (!same && std::getenv("BENCH_DEBUG")) {
      for (std::size_t i = 0; i < std::max(n.size(), a->candidates.size()); ++i) {
        std::fprintf(stderr, "  %zu naive %s %.12f | engine %s %.12f\n", i,
                     i < n.size() ? n[i].name.c_str() : "-", i < n.size() ? n[i].sim : 0.0,
                     i < a->candidates.size() ? a->candidates[i].configuration.c_str() : "-",
                     i < a->candidates.size() ? a->candidates[i].similarity : 0.0);
      }
    }
  }

  std::printf("| %zu | %d | %.1f | %.2f | %.4f | %.4f | %.2f | %.2f | %.3f | %.1f | %.4f | %.4f | %.4f | %.1f | %d/%d | %d/%zu | %.0f%% | %.4f | %.2f | %.4f | %.4f | %.1f |\n",
              evaluations, state_features, build_s, bandwidth, floor_ms, full_ms, floor_bytes / (full_ms * 1e6),
              full_ms / floor_ms, naive_ms, naive_ms / full_ms, pruned_ms, near_full_ms,
              near_pruned_ms, near.ratio, same_pruned, 2 * query_count + kStreamQueries,
              same_naive, naive_queries.size(), blocks ? 100.0 * static_cast<double>(skipped) / static_cast<double>(blocks) : 0.0,
              cells.a_ms, cells.ratio, Median(stream_full), Median(stream_pruned), stream_ratio);
  std::fflush(stdout);
}

// The wide library (MakeWideLibrary): full scan and pruned, random and near queries, k = 5.
void RunWide(std::size_t evaluations, int configurations, int query_count) {
  Library lib = MakeWideLibrary(evaluations, configurations, 99 + evaluations);
  auto built = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  if (!built.ok()) {
    std::fprintf(stderr, "build failed: %s\n", built.status().ToString().c_str());
    std::exit(1);
  }
  std::shared_ptr<const query::Snapshot> snapshot = *built;
  std::mt19937_64 rng(11);
  std::vector<QueryRequest> random_queries, near_queries;
  for (int i = 0; i < query_count; ++i) random_queries.push_back(RandomQuery(lib.schema, rng));
  for (int i = 0; i < query_count; ++i) near_queries.push_back(NearQuery(lib, rng));
  for (auto* set : {&random_queries, &near_queries}) {
    for (auto& q : *set) q.k = 5;
  }
  query::RetrieveOptions full, pruned, lanes;
  full.block_pruning = false;
  lanes.cell_filter = false;  // the pruned scan without cell codes (session 5's)
  auto engine = [&](const query::RetrieveOptions& options) {
    return [&snapshot, options](const QueryRequest& q) {
      auto answer = query::Retrieve(*snapshot, q, options);
      benchmark::DoNotOptimize(answer);
    };
  };
  const PairTimes random = MedianPair(random_queries, evaluations, engine(full), engine(pruned));
  const PairTimes near = MedianPair(near_queries, evaluations, engine(full), engine(pruned));
  int same = 0;
  for (const auto* set : {&random_queries, &near_queries}) {
    for (const auto& q : *set) {
      query::RetrieveStats stats;
      same += SameTopK(*query::Retrieve(*snapshot, q, full),
                       *query::Retrieve(*snapshot, q, pruned, &stats));
      if (std::getenv("BENCH_DEBUG")) {
        std::fprintf(stderr, "wide %s: evaluated %zu of %zu configs; blocks %zu of %zu\n",
                     set == &near_queries ? "near" : "random", stats.configurations_evaluated,
                     lib.configurations.size(), stats.blocks_scanned,
                     stats.blocks_scanned + stats.blocks_skipped);
      }
    }
  }
  std::printf("| %zu | %d | %zu | %.4f | %.4f | %.4f | %.4f | %d/%d |\n", evaluations,
              configurations, snapshot->block_count(), random.a_ms, random.b_ms, near.a_ms,
              near.b_ms, same, 2 * query_count);
  std::fflush(stdout);
}

}  // namespace
}  // namespace bblib

int main(int argc, char** argv) {
  bool large = false;
  bool wide = false;  // the few-configurations library instead (RunWide)
  std::vector<int> features;
  int queries = 21;
  std::vector<std::size_t> sizes = {10000, 100000, 1000000};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--large") == 0) {
      large = true;
    } else if (std::strcmp(argv[i], "--wide") == 0) {
      wide = true;
    } else if (std::strcmp(argv[i], "--queries") == 0 && i + 1 < argc) {
      queries = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--features") == 0 && i + 1 < argc) {
      features = {std::atoi(argv[++i])};
    } else if (std::strcmp(argv[i], "--sizes") == 0 && i + 1 < argc) {
      sizes.clear();
      for (char* token = std::strtok(argv[++i], ","); token; token = std::strtok(nullptr, ",")) {
        sizes.push_back(std::strtoull(token, nullptr, 10));
      }
    } else {
      std::fprintf(stderr, "usage: %s [--large] [--wide] [--queries N] [--sizes A,B,...] [--features 4|8]\n",
                   argv[0]);
      return 2;
    }
  }
  if (large) sizes.push_back(4000000);
  if (features.empty() || features[0] < 1 || features[0] > 16) features = {4, 8};
  if (wide) {
    std::printf("Few configurations tried in many contexts (4 state features, k = 5), medians:\n\n");
    std::printf("| evaluations | configurations | blocks | random: full ms | random: pruned ms | near: full ms | near: pruned ms | pruned top-k = full |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (std::size_t n : sizes) bblib::RunWide(n, 10, queries);
    return 0;
  }
  std::printf("read bandwidth: a sum over 512 MiB, median of 7, measured before each library\n\n");
  std::printf("| evaluations | state features | build s | read GB/s | floor ms | engine ms | engine GB/s | engine/floor | naive ms | naive/engine | pruned ms | near: full ms | near: pruned ms | near speedup | pruned top-k = full | naive top-k = engine | near: blocks skipped | near: lanes ms | near: lanes / cells | near stream: full ms | near stream: pruned ms | near stream speedup |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : sizes) {
    for (int s : features) bblib::RunSize(n, s, queries);
  }
  return 0;
}
