// Incremental snapshot updates equal a rebuild, share what they do not touch, and refuse bad
// input without changing anything.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <random>
#include <tuple>

#include "answer_matchers.h"
#include "oracle.h"
#include "query/block_list.h"
#include "query/engine.h"
#include "query/prepared_query.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

using Key = std::tuple<std::string, std::vector<int>, std::string>;
Key KeyOf(const EvaluationRecord& e) { return {e.configuration, e.context.bins, e.setup}; }

void ExpectIdenticalAnswers(const query::Snapshot& a, const query::Snapshot& b, const Schema& schema,
                            int queries) {
  for (int i = 0; i < queries; ++i) {
    QueryRequest q = MakeRandomQuery(static_cast<std::uint64_t>(500 + i), schema);
    auto x = query::Retrieve(a, q);
    auto y = query::Retrieve(b, q);
    ASSERT_TRUE(x.ok() && y.ok());
    ASSERT_EQ(x->candidates.size(), y->candidates.size()) << "query " << i;
    for (std::size_t c = 0; c < x->candidates.size(); ++c) {
      EXPECT_EQ(x->candidates[c].configuration, y->candidates[c].configuration);
      EXPECT_EQ(x->candidates[c].similarity, y->candidates[c].similarity);  // bit for bit
      EXPECT_EQ(x->candidates[c].evaluation.n, y->candidates[c].evaluation.n);
    }
    ASSERT_EQ(x->choice.has_value(), y->choice.has_value());
    if (x->choice) {
      EXPECT_EQ(x->choice->parameters, y->choice->parameters);
    }
    EXPECT_EQ(x->rejected.size(), y->rejected.size());
  }
}

TEST(SnapshotUpdateTest, IncrementalUpdatesEqualARebuild) {
  RandomLibraryOptions options;
  options.configurations = 300;
  RandomLibrary lib = MakeRandomLibrary(21, options);
  std::mt19937_64 rng(5);

  // Base: the first 200 configurations and 80% of their evaluations.
  std::vector<ConfigurationSpec> base_configs(lib.configurations.begin(),
                                              lib.configurations.begin() + 200);
  std::vector<ConfigurationSpec> later_configs(lib.configurations.begin() + 200,
                                               lib.configurations.end());
  std::map<Key, EvaluationRecord> state;  // what the library holds, for the rebuild
  std::vector<EvaluationRecord> base, later;
  for (const auto& e : lib.evaluations) {
    bool known = e.configuration < later_configs.front().name;
    if (known && rng() % 5 != 0) {
      base.push_back(e);
      state[KeyOf(e)] = e;
    } else {
      later.push_back(e);
    }
  }
  auto snapshot = query::Snapshot::Build(lib.schema, base_configs, lib.behaviors, base);
  ASSERT_TRUE(snapshot.ok());
  std::shared_ptr<const query::Snapshot> current = *snapshot;

  // One experience at a time (an updated evaluation), as the server applies them.
  for (int i = 0; i < 200; ++i) {
    EvaluationRecord e = base[rng() % base.size()];
    e = state[KeyOf(e)];
    e.stats.n += 1;
    e.stats.failures += static_cast<std::int64_t>(rng() % 2);
    e.stats.features[0].mean += 3;
    state[KeyOf(e)] = e;
    auto next = current->Apply({e});
    ASSERT_TRUE(next.ok()) << next.status().ToString();
    EXPECT_GE((*next)->SharedBlocks(*current), current->block_count() - 1);  // one block copied
    current = *next;
  }
  // New evaluations of known and new configurations, in three groups of batches; the first
  // batch of a group brings the group's configurations.
  std::map<std::string, std::size_t> config_group;
  for (std::size_t c = 0; c < later_configs.size(); ++c) config_group[later_configs[c].name] = c * 3 / later_configs.size();
  std::vector<std::vector<EvaluationRecord>> groups(3);
  for (const auto& e : later) {
    auto found = config_group.find(e.configuration);
    groups[found == config_group.end() ? rng() % 3 : found->second].push_back(e);
  }
  for (std::size_t g = 0; g < 3; ++g) {
    std::vector<ConfigurationSpec> configs;
    for (const auto& c : later_configs) {
      if (config_group[c.name] == g) configs.push_back(c);
    }
    for (std::size_t from = 0; from < groups[g].size() || !configs.empty(); from += 37) {
      std::vector<EvaluationRecord> batch;
      for (std::size_t i = from; i < groups[g].size() && i < from + 37; ++i) {
        batch.push_back(groups[g][i]);
        state[KeyOf(groups[g][i])] = groups[g][i];
      }
      auto next = current->Apply(batch, configs);
      ASSERT_TRUE(next.ok()) << next.status().ToString();
      current = *next;
      configs.clear();
    }
  }
  const std::size_t next_config = later_configs.size();
  // Removals: evaluations left without contributions (n = 0).
  std::vector<EvaluationRecord> removals;
  for (auto& [key, e] : state) {
    if (rng() % 10 == 0) {
      EvaluationRecord gone = e;
      gone.stats = {};
      removals.push_back(gone);
    }
  }
  for (const auto& gone : removals) state.erase(KeyOf(gone));
  auto next = current->Apply(removals);
  ASSERT_TRUE(next.ok());
  current = *next;

  std::vector<EvaluationRecord> all;
  std::vector<ConfigurationSpec> all_configs = base_configs;
  all_configs.insert(all_configs.end(), later_configs.begin(), later_configs.begin() +
                                                                   static_cast<std::ptrdiff_t>(next_config));
  for (auto& [key, e] : state) all.push_back(e);
  auto rebuilt = query::Snapshot::Build(lib.schema, all_configs, lib.behaviors, all);
  ASSERT_TRUE(rebuilt.ok());
  EXPECT_EQ(current->evaluation_count(), all.size());
  EXPECT_EQ(current->configuration_count(), all_configs.size());
  ExpectIdenticalAnswers(*current, **rebuilt, lib.schema, 80);

  // And both agree with the oracle on the final content, also through the pruned scan with
  // the updated blocks' cell codes and without them.
  std::size_t cell_blocks = 0;
  for (int i = 0; i < 20; ++i) {
    QueryRequest q = MakeRandomQuery(static_cast<std::uint64_t>(900 + i), lib.schema);
    const OracleResult oracle = OracleRetrieve(lib.schema, all_configs, lib.behaviors, all, q);
    for (int mode : {0, 1, 2}) {
      query::RetrieveOptions retrieve;
      if (mode > 0) retrieve.min_blocks_to_prune_per_feature = 0;
      retrieve.cell_filter = mode == 1;
      query::RetrieveStats stats;
      auto answer = query::Retrieve(*current, q, retrieve, &stats);
      ASSERT_TRUE(answer.ok());
      ExpectSameAnswer(*answer, oracle, "updated query " + std::to_string(i) + " mode " +
                                            std::to_string(mode));
      cell_blocks += stats.cell_blocks;
    }
  }
  EXPECT_GT(cell_blocks, 0u);
}

TEST(SnapshotUpdateTest, AGrowingConfigurationSplitsItsBlockAndStaysExact) {
  RandomLibrary lib = MakeRandomLibrary(8, {});
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  std::shared_ptr<const query::Snapshot> current = *snapshot;
  std::size_t blocks = current->block_count();
  std::vector<EvaluationRecord> all = lib.evaluations;
  std::mt19937_64 rng(3);
  std::set<Key> keys;
  for (const auto& e : all) keys.insert(KeyOf(e));
  for (int i = 0; i < 600; ++i) {
    EvaluationRecord e = lib.evaluations[rng() % 4];  // a few configurations grow
    for (std::size_t f = 0; f < e.context.bins.size(); ++f) {
      e.context.bins[f] = static_cast<int>(rng() % static_cast<std::uint64_t>(lib.schema.state[f].MaxBin() + 1));
    }
    if (!keys.insert(KeyOf(e)).second) continue;
    all.push_back(e);
    auto next = current->Apply({e});
    ASSERT_TRUE(next.ok());
    current = *next;
  }
  EXPECT_GT(current->block_count(), blocks);
  EXPECT_EQ(current->evaluation_count(), all.size());
  for (int i = 0; i < 30; ++i) {
    QueryRequest q = MakeRandomQuery(static_cast<std::uint64_t>(i), lib.schema);
    auto answer = query::Retrieve(*current, q);
    ASSERT_TRUE(answer.ok());
    ExpectSameAnswer(*answer, OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, all, q),
                     "grown query " + std::to_string(i));
  }
}

// One update that both overfills a block (new setups of the contexts it holds: twins join
// their block) and brings an evaluation in a new context (the tail block) splits the block and
// stays exact.
TEST(SnapshotUpdateTest, ASplitAndANewContextInOneUpdate) {
  RandomLibrary lib = MakeRandomLibrary(12, {});
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  const std::size_t blocks = (*snapshot)->block_count();
  std::vector<EvaluationRecord> all = lib.evaluations, batch;
  // Twins of the first evaluations (same configuration and context) under new setups.
  for (std::size_t i = 0; i < 100 && i < lib.evaluations.size(); ++i) {
    for (int s = 0; s < 3; ++s) {
      EvaluationRecord twin = lib.evaluations[i];
      twin.setup = "sim:twin" + std::to_string(s);
      batch.push_back(twin);
    }
  }
  EvaluationRecord fresh = lib.evaluations.front();  // a context no evaluation has
  for (std::size_t f = 0; f < fresh.context.bins.size(); ++f) {
    fresh.context.bins[f] = lib.schema.state[f].MaxBin();
  }
  fresh.setup = "real:fresh";
  batch.push_back(fresh);
  std::map<Key, EvaluationRecord> content;  // the last record of a key wins
  for (const auto* records : {&lib.evaluations, &batch}) {
    for (const auto& e : *records) content[KeyOf(e)] = e;
  }
  all.clear();
  for (auto& [key, e] : content) all.push_back(e);
  auto next = (*snapshot)->Apply(batch);
  ASSERT_TRUE(next.ok()) << next.status().ToString();
  EXPECT_GT((*next)->block_count(), blocks);
  EXPECT_EQ((*next)->evaluation_count(), all.size());
  for (int i = 0; i < 30; ++i) {
    QueryRequest q = MakeRandomQuery(static_cast<std::uint64_t>(40 + i), lib.schema);
    auto answer = query::Retrieve(**next, q);
    ASSERT_TRUE(answer.ok());
    ExpectSameAnswer(*answer, OracleRetrieve(lib.schema, lib.configurations, lib.behaviors, all, q),
                     "split query " + std::to_string(i));
  }
}

TEST(SnapshotUpdateTest, BadUpdatesAreRefusedAndChangeNothing) {
  RandomLibrary lib = MakeRandomLibrary(4, {});
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  query::SnapshotHolder holder(*snapshot);

  EvaluationRecord unknown = lib.evaluations[0];
  unknown.configuration = "no_such_configuration";
  Status status = holder.Update({lib.evaluations[1], unknown});
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(status.details().at("field"), "/evaluations/1/configuration");
  EXPECT_EQ(holder.Get(), *snapshot);

  EvaluationRecord bad_bin = lib.evaluations[0];
  bad_bin.context.bins[0] = 1000;
  EXPECT_EQ(holder.Update({bad_bin}).code(), StatusCode::kUnprocessable);
  ConfigurationSpec missing_behavior = lib.configurations[0];
  missing_behavior.name = "new_one";
  missing_behavior.behaviors = {{"no_such_behavior", 1}};
  EXPECT_EQ(holder.Update({}, {missing_behavior}).code(), StatusCode::kUnprocessable);
  EXPECT_EQ(holder.Get(), *snapshot);
  EXPECT_EQ(holder.Get()->configuration_count(), lib.configurations.size());
}

// Snapshot::TaskUpperBound bounds the Sim^Task of every evaluation of its configuration, after
// a build and after updates that move means anywhere (the box only widens), for random queries
// with both missing policies.
TEST(SnapshotUpdateTest, TaskBoundsCoverEveryEvaluationAfterUpdates) {
  RandomLibraryOptions options;
  options.configurations = 40;
  options.missing_rate = 0.2;
  RandomLibrary lib = MakeRandomLibrary(61, options);
  auto built = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors,
                                      lib.evaluations);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  std::map<std::string, std::uint32_t> ids;
  for (std::size_t c = 0; c < lib.configurations.size(); ++c) {
    ids[lib.configurations[c].name] = static_cast<std::uint32_t>(c);
  }
  std::map<Key, EvaluationRecord> state;
  for (const auto& e : lib.evaluations) state[KeyOf(e)] = e;
  auto check = [&](const query::Snapshot& snapshot, const std::string& label) {
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
      QueryRequest request = MakeRandomQuery(300 + seed, lib.schema);
      auto prepared = query::PrepareQuery(request, snapshot.schema(), snapshot.setups());
      ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
      for (const auto& [key, e] : state) {
        // SPEC section 4 eq. 4 on e's means.
        double sum = 0, weights = 0;
        for (const TaskTerm& term : request.task) {
          if (!(term.weight > 0)) continue;
          const auto& feature = lib.schema.performance[term.feature];
          const FeatureStats& stats = e.stats.features[term.feature];
          double target = term.value ? feature.Normalize(*term.value)
                          : feature.optimum == Optimum::kMax ? 1.0 : 0.0;
          double error = prepared->missing_error;
          if (!stats.empty()) {
            double d = target - feature.Normalize(stats.mean);
            error = d * d;
          }
          sum += term.weight * error;
          weights += term.weight;
        }
        const double task = weights > 0 ? 1 - sum / weights : 1.0;
        const double bound = snapshot.TaskUpperBound(ids[e.configuration], *prepared);
        ASSERT_GE(bound + 1e-12, task) << label << " seed " << seed << " " << e.configuration;
      }
    }
  };
  check(**built, "built");
  // Means moved to random places, a few at a time.
  std::mt19937_64 rng(9);
  std::shared_ptr<const query::Snapshot> current = *built;
  for (int round = 0; round < 20; ++round) {
    std::vector<EvaluationRecord> batch;
    for (int i = 0; i < 5; ++i) {
      auto it = std::next(state.begin(), static_cast<long>(rng() % state.size()));
      EvaluationRecord e = it->second;
      for (std::size_t j = 0; j < e.stats.features.size(); ++j) {
        const auto& feature = lib.schema.performance[j];
        if (e.stats.features[j].empty()) continue;
        e.stats.features[j].mean = feature.min + (feature.max - feature.min) *
                                                     static_cast<double>(rng() % 1000) / 999.0;
      }
      it->second = e;
      batch.push_back(e);
    }
    auto next = current->Apply(batch);
    ASSERT_TRUE(next.ok()) << next.status().ToString();
    current = *next;
  }
  check(*current, "updated");
}

// The per-configuration block list keeps up to kInline entries in place and the rest on the
// heap; both sides keep order through growth and removal, and copies are independent.
TEST(SnapshotUpdateTest, BlockListsKeepTheirBlocksInOrderAcrossTheInlineLimit) {
  query::BlockList list;
  std::vector<std::uint32_t> expected;
  for (std::uint32_t b = 0; b < 2 * query::BlockList::kInline + 1; ++b) {
    list.push_back(10 * b);
    expected.push_back(10 * b);
    ASSERT_EQ(std::vector<std::uint32_t>(list.begin(), list.end()), expected) << b;
  }
  query::BlockList copy = list;
  while (!expected.empty()) {
    const std::uint32_t gone = expected[expected.size() / 2];
    list.Erase(gone);
    std::erase(expected, gone);
    ASSERT_EQ(std::vector<std::uint32_t>(list.begin(), list.end()), expected) << gone;
  }
  EXPECT_TRUE(list.empty());
  EXPECT_EQ(copy.size(), 2 * query::BlockList::kInline + 1);
  EXPECT_EQ(*(copy.end() - 1), 10 * 2 * query::BlockList::kInline);
}

}  // namespace
}  // namespace bblib::testing
