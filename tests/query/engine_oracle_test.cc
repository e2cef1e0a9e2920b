// The engine against the brute-force oracle on random libraries, for every option.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "answer_matchers.h"
#include "oracle.h"
#include "query/engine.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

struct Variant {
  const char* name;
  RandomLibraryOptions options;
};

// `filtered`: at least a quarter of the queries use the cell filter (libraries of more blocks
// than the pruned scan's seeds).
void RunVariant(const Variant& variant, int libraries, int queries, bool filtered_often = false) {
  int compared = 0, with_choice = 0, filtered = 0;
  for (int l = 0; l < libraries; ++l) {
    RandomLibrary lib = MakeRandomLibrary(1000 + static_cast<std::uint64_t>(l), variant.options);
    auto snapshot =
        query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
    ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
    for (int i = 0; i < queries; ++i) {
      QueryRequest request = MakeRandomQuery(static_cast<std::uint64_t>(l * 1000 + i), lib.schema);
      OracleResult oracle =
          OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, lib.evaluations, request);
      std::string label = std::string(variant.name) + " library " + std::to_string(l) +
                          " query " + std::to_string(i);
      // Full scan; pruned with the cell filter (its scalar kernel on odd queries); pruned
      // by lanes only.
      for (int mode : {0, 1, 2}) {
        query::RetrieveOptions options;
        options.block_pruning = mode != 0;
        options.cell_filter = mode == 1;
        options.portable_cells = i % 2 == 1;
        options.min_blocks_to_prune_per_feature = 0;  // the pruned path however small
        query::RetrieveStats stats;
        auto answer = query::Retrieve(**snapshot, request, options, &stats);
        ASSERT_TRUE(answer.ok()) << answer.status().ToString();
        const char* names[] = {" full", " cells", " lanes"};
        if (!ExpectSameAnswer(*answer, oracle, label + names[mode])) return;
        if (mode == 0 && answer->choice) ++with_choice;
        if (stats.cell_blocks > 0) ++filtered;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, libraries * queries);
  EXPECT_GT(with_choice, compared / 2);  // the random queries mostly have an answer
  if (filtered_often) {
    EXPECT_GT(filtered, compared / 4) << "the cell filter was rarely used";
  }
}

TEST(EngineOracleTest, ContinuousLibraries) {
  RunVariant({"continuous", {}}, 6, 60);
}

TEST(EngineOracleTest, CoarseLibrariesWithManyTies) {
  RandomLibraryOptions options;
  options.coarse = true;
  RunVariant({"coarse", options}, 6, 60);
}

TEST(EngineOracleTest, MissingFeaturesBothPolicies) {
  RandomLibraryOptions options;
  options.missing_rate = 0.2;
  RunVariant({"missing", options}, 6, 60);
}

TEST(EngineOracleTest, LargeConfigurationsAndHighFailureRates) {
  RandomLibraryOptions options;
  options.configurations = 400;
  options.max_evaluations_per_configuration = 12;
  options.failure_rate = 0.3;
  RunVariant({"large", options}, 2, 40, /*filtered_often=*/true);
}

// k above the number of configurations (and queries whose every configuration is rejected)
// keep the threshold at -infinity for the whole scan: the pruned scan must still visit each
// block once, so that no configuration is evaluated, listed or ranked twice.
TEST(EngineOracleTest, ThresholdThatNeverRisesVisitsEachBlockOnce) {
  RandomLibraryOptions options;
  options.configurations = 600;  // more blocks than the pruned scan's seeds
  RandomLibrary lib = MakeRandomLibrary(31, options);
  for (auto& e : lib.evaluations) {  // a failure in every evaluation: criticism can reject all
    e.stats.failures = std::max<std::int64_t>(e.stats.failures, 1);
    e.stats.n = std::max(e.stats.n, e.stats.failures);
  }
  auto snapshot =
      query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
  ASSERT_GT((*snapshot)->block_count(), 4u);
  for (int i = 0; i < 6; ++i) {
    QueryRequest request = MakeRandomQuery(900 + static_cast<std::uint64_t>(i), lib.schema);
    request.k = 10000;
    request.min_relative_similarity = 0;
    if (i % 2 == 1) {  // every configuration rejected: no survivor ever sets a threshold
      request.criticize = true;
      request.max_failure_rate = 0;
    }
    OracleResult oracle =
        OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, lib.evaluations, request);
    query::RetrieveOptions pruned;  // the pruned scan, where the seeds were visited twice
    pruned.min_blocks_to_prune_per_feature = 0;
    auto answer = query::Retrieve(**snapshot, request, pruned);
    ASSERT_TRUE(answer.ok()) << answer.status().ToString();
    if (!ExpectSameAnswer(*answer, oracle, "k 10000 query " + std::to_string(i))) return;
    std::set<std::string> names;
    for (const auto& c : answer->candidates) {
      EXPECT_TRUE(names.insert(c.configuration).second) << "twice: " << c.configuration;
    }
  }
}

// Queries at stored contexts asking for their means: the threshold is high, so the pruned scan
// skips lanes inside the blocks it reads (query/scan.h LaneUpperBounds); answers stay the
// oracle's, and the test fails if no lane was ever skipped.
TEST(EngineOracleTest, LanePruningOnQueriesNearStoredContexts) {
  for (double missing_rate : {0.0, 0.15}) {
    RandomLibraryOptions options;
    options.configurations = 1500;
    options.missing_rate = missing_rate;
    RandomLibrary lib = MakeRandomLibrary(77, options);
    auto snapshot =
        query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
    ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
    std::size_t lanes_skipped = 0, lanes_scanned = 0, cell_blocks = 0, cell_candidates = 0;
    for (int i = 0; i < 40; ++i) {
      QueryRequest request = MakeRandomQuery(500 + static_cast<std::uint64_t>(i), lib.schema);
      const EvaluationRecord& e = lib.evaluations[static_cast<std::size_t>(i) * 7919 %
                                                  lib.evaluations.size()];
      for (auto& term : request.state) {
        if (e.context.bins[term.feature] != Context::kMissing) {
          term.value = e.context.Value(lib.schema, term.feature);
        }
      }
      for (auto& term : request.task) {
        const FeatureStats& stats = e.stats.features[term.feature];
        if (term.value && !stats.empty()) term.value = stats.mean;
      }
      OracleResult oracle =
          OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, lib.evaluations, request);
      for (bool cells : {false, true}) {
        query::RetrieveStats stats;
        query::RetrieveOptions pruned;
        pruned.min_blocks_to_prune_per_feature = 0;
        pruned.cell_filter = cells;
        auto answer = query::Retrieve(**snapshot, request, pruned, &stats);
        ASSERT_TRUE(answer.ok()) << answer.status().ToString();
        if (!ExpectSameAnswer(*answer, oracle,
                              "near query " + std::to_string(i) + (cells ? " cells" : " lanes"))) {
          return;
        }
        if (cells) {
          cell_blocks += stats.cell_blocks;
          cell_candidates += stats.cell_candidates;
        } else {
          lanes_skipped += stats.lanes_skipped;
          lanes_scanned += stats.lanes_scanned;
        }
      }
    }
    EXPECT_GT(lanes_skipped, 0u) << "missing rate " << missing_rate;
    EXPECT_GT(lanes_scanned, 0u) << "missing rate " << missing_rate;
    // The cells let through far fewer slots than the blocks they read hold.
    EXPECT_GT(cell_blocks, 0u) << "missing rate " << missing_rate;
    EXPECT_LT(cell_candidates, cell_blocks * 16) << "missing rate " << missing_rate;
  }
}

// A few configurations tried in many contexts, told apart by the velocity they walk at (each
// its own band of velocity_x means): after the seeds, the configurations whose task box cannot
// reach the threshold are settled and the scan ends early. Answers equal the oracle's, also
// after updates that move a configuration's means into another band (its box must widen).
TEST(EngineOracleTest, FewConfigurationsTriedInManyContextsSettleByTheirTaskBoxes) {
  RandomLibraryOptions options;
  options.configurations = 4;
  options.max_evaluations_per_configuration = 400;
  RandomLibrary lib = MakeRandomLibrary(55, options);
  std::map<std::string, int> index;
  for (std::size_t c = 0; c < lib.configurations.size(); ++c) {
    index[lib.configurations[c].name] = static_cast<int>(c);
  }
  const PerformanceFeature& velocity = lib.schema.performance[0];
  const double band = (velocity.max - velocity.min) / 4;
  auto band_mean = [&](int k, std::size_t i) {
    return velocity.min + band * (k + 0.2 + 0.5 * static_cast<double>(i % 7) / 7);
  };
  for (std::size_t i = 0; i < lib.evaluations.size(); ++i) {
    FeatureStats& stats = lib.evaluations[i].stats.features[0];
    if (!stats.empty()) stats.mean = band_mean(index[lib.evaluations[i].configuration], i);
  }
  auto query_at = [&](int i) {  // at a stored evaluation's context, asking for its means
    QueryRequest request = MakeRandomQuery(700 + static_cast<std::uint64_t>(i), lib.schema);
    const EvaluationRecord& e =
        lib.evaluations[static_cast<std::size_t>(i) * 7919 % lib.evaluations.size()];
    for (auto& term : request.state) {
      if (e.context.bins[term.feature] != Context::kMissing) {
        term.value = e.context.Value(lib.schema, term.feature);
      }
    }
    std::erase_if(request.task, [](const TaskTerm& t) { return t.feature == 0; });
    request.task.push_back({0, 0.0, 8.0});  // the velocity decides
    for (auto& term : request.task) {
      const FeatureStats& stats = e.stats.features[term.feature];
      if (term.value && !stats.empty()) term.value = stats.mean;
    }
    request.k = 1 + i % 3;
    return request;
  };
  auto compare = [&](const query::Snapshot& snapshot, const std::string& label,
                     std::size_t& ended_early) {
    for (int i = 0; i < 48; ++i) {
      QueryRequest request = query_at(i);
      OracleResult oracle =
          OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, lib.evaluations, request);
      for (bool pruning : {true, false}) {
        query::RetrieveOptions retrieve;
        retrieve.block_pruning = pruning;
        query::RetrieveStats stats;
        auto answer = query::Retrieve(snapshot, request, retrieve, &stats);
        ASSERT_TRUE(answer.ok()) << answer.status().ToString();
        if (!ExpectSameAnswer(*answer, oracle, label + " query " + std::to_string(i))) return;
        if (stats.blocks_scanned < snapshot.block_count()) ++ended_early;
      }
    }
  };
  auto built =
      query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  ASSERT_GT((*built)->block_count(), 8u);
  std::size_t ended_early = 0;
  compare(**built, "built", ended_early);
  EXPECT_GT(ended_early, 48u) << "the task boxes should end most scans after the seeds";

  // Every third evaluation of configuration k moves into band (k + 2) % 4, in one update.
  std::vector<EvaluationRecord> moved;
  for (std::size_t i = 0; i < lib.evaluations.size(); i += 3) {
    EvaluationRecord& e = lib.evaluations[i];
    if (e.stats.features[0].empty()) continue;
    e.stats.features[0].mean = band_mean((index[e.configuration] + 2) % 4, i);
    moved.push_back(e);
  }
  auto updated = (*built)->Apply(moved);
  ASSERT_TRUE(updated.ok()) << updated.status().ToString();
  std::size_t ended_early_after = 0;
  compare(**updated, "updated", ended_early_after);
  EXPECT_GT(ended_early_after, 24u);
}

TEST(EngineOracleTest, EveryBallparkWithTheSameSeedIsRepeatable) {
  RandomLibrary lib = MakeRandomLibrary(7, {});
  auto snapshot =
      query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  for (auto method : {BallparkMethod::kRandom, BallparkMethod::kWeighted}) {
    std::set<std::string> picks;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      QueryRequest request = MakeRandomQuery(3, lib.schema);
      request.ballpark = method;
      request.criticize = false;
      request.k = 6;
      request.min_relative_similarity = 0;
      request.seed = seed;
      auto first = query::Retrieve(**snapshot, request);
      auto second = query::Retrieve(**snapshot, request);
      ASSERT_TRUE(first.ok() && second.ok());
      ASSERT_TRUE(first->choice && second->choice);
      EXPECT_EQ(*first->choice->configuration, *second->choice->configuration);
      picks.insert(*first->choice->configuration);
    }
    EXPECT_GT(picks.size(), 2u) << "draws over 40 seeds should pick several candidates";
  }
}

}  // namespace
}  // namespace bblib::testing
