// Schema versions 2 and 3 (an experience's values and an evaluation's statistics as BLOBs of
// their rows, experience_values.h): a library written with the version-1 tables migrates bit
// for bit and read-only opens of it are refused. Real files, closed and reopened.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "storage/casebase_table.h"
#include "storage/content_table.h"
#include "storage/evaluation_table.h"
#include "storage/file_check.h"
#include "storage/migrator.h"
#include "storage/transaction.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {


constexpr const char* kUuid = "aaaaaaaa-bbbb-4ccc-8ddd-eeeeeeeeeeee";

// Writes `experiences` (in order) into a new library at schema version 1 exactly as the
// version-1 writer laid them out: one experience_state row per given state value, one
// experience_performance row per given mean (std NULL when not given), the evaluations folded
// in contribution order. Returns each evaluation's stats by (configuration, context key, setup).
std::map<std::string, EvaluationStats> WriteVersionOneLibrary(
    const std::string& path, const std::vector<Experience>& experiences) {
  std::map<std::string, EvaluationStats> evaluations;
  auto opened = Connection::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, path);
  EXPECT_TRUE(opened.ok());
  if (!opened.ok()) return evaluations;
  Connection* c = opened->get();
  EXPECT_TRUE(c->Exec("PRAGMA application_id = " + std::to_string(kApplicationId)).ok());
  EXPECT_TRUE(c->Exec("PRAGMA journal_mode = WAL").ok());
  EXPECT_TRUE(Migrate(c, EmbeddedMigrations(), 1).ok());
  auto scope = WriteScope::Begin(c);
  EXPECT_TRUE(scope.ok());
  EXPECT_TRUE(c->Exec(std::string("INSERT INTO meta VALUES ('uuid', '") + kUuid + "')").ok());
  Schema schema = ReferenceHexapodSchema();
  EXPECT_TRUE(InsertCaseBase(c, schema).ok());
  auto info = LoadCaseBase(c, "hexapod");
  EXPECT_TRUE(info.ok() && info->has_value());
  const CaseBaseInfo& casebase = **info;
  std::map<std::string, ConfigRef> configurations;
  for (int i = 1; i <= 3; ++i) {
    std::string n = std::to_string(i);
    std::int64_t id = 0;
    EXPECT_TRUE(PutBehaviorRow(c, casebase, ParameterBehavior("b" + n, 40.0 * i),
                               NamePolicy::kConflict, &id).ok());
    EXPECT_TRUE(PutConfigurationRow(c, casebase, Config("c" + n, "b" + n),
                                    NamePolicy::kConflict, nullptr, &id).ok());
    configurations["c" + n] = *ConfigurationRef(c, id);
  }
  std::map<EvaluationKey, std::pair<std::int64_t, EvaluationStats>> rows;
  std::int64_t id = 0;
  for (const Experience& e : experiences) {
    const ConfigRef& configuration = configurations.at(e.configuration);
    Context context = Context::Discretize(schema, e.state);
    bool created = false;
    std::int64_t context_id = *FindOrCreateContext(c, casebase, context, &created);
    EvaluationKey key{configuration.id, context_id, e.setup};
    auto found = rows.find(key);
    if (found == rows.end()) {
      EvaluationStats empty;
      empty.features.resize(schema.performance.size());
      found = rows.emplace(key, std::make_pair(*InsertEvaluation(c, key), empty)).first;
    }
    ++id;
    auto insert = c->Prepare(
        "INSERT INTO experiences (id, casebase_id, origin, experience_id, digest, "
        "configuration_id, setup, source, outcome, committed_at_ms, evaluation_id) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert->Bind(1, id).Bind(2, casebase.id).Bind(3, e.origin).Bind(4, e.experience_id);
    insert->Bind(5, e.ContentDigest(schema, configuration.hash)).Bind(6, configuration.id);
    insert->Bind(7, e.setup).Bind(8, e.source);
    insert->Bind(9, std::string_view(OutcomeName(e.outcome))).Bind(10, e.committed_at_ms);
    insert->Bind(11, found->second.first);
    EXPECT_TRUE(insert->Run().ok());
    for (std::size_t i = 0; i < e.state.size(); ++i) {
      if (std::isnan(e.state[i])) continue;
      auto row = c->Prepare(
          "INSERT INTO experience_state (experience_id, feature_id, value) VALUES (?, ?, ?)");
      row->Bind(1, id).Bind(2, casebase.state_ids[i]).Bind(3, e.state[i]);
      EXPECT_TRUE(row->Run().ok());
    }
    std::vector<std::pair<double, double>> values;
    for (std::size_t i = 0; i < e.performance.size(); ++i) {
      values.emplace_back(e.performance[i].mean, e.performance[i].std);
      if (std::isnan(e.performance[i].mean)) continue;
      auto row = c->Prepare("INSERT INTO experience_performance (experience_id, feature_id, "
                            "mean, std) VALUES (?, ?, ?, ?)");
      row->Bind(1, id).Bind(2, casebase.performance_ids[i]).Bind(3, e.performance[i].mean);
      if (std::isnan(e.performance[i].std)) {
        row->BindNull(4);
      } else {
        row->Bind(4, e.performance[i].std);
      }
      EXPECT_TRUE(row->Run().ok());
    }
    AddExperienceValues(e.outcome == Outcome::kFailure, values, &found->second.second);
    evaluations[e.configuration + "|" + context.Key(schema) + "|" + e.setup] =
        found->second.second;
  }
  // The evaluations as version 1 stored them: n and failures, a row per non-empty feature.
  for (const auto& [key, row] : rows) {
    auto update = c->Prepare("UPDATE evaluations SET n = ?, failures = ? WHERE id = ?");
    update->Bind(1, row.second.n).Bind(2, row.second.failures).Bind(3, row.first);
    EXPECT_TRUE(update->Run().ok());
    for (std::size_t i = 0; i < row.second.features.size(); ++i) {
      const FeatureStats& f = row.second.features[i];
      if (f.count == 0 && f.cycle_count == 0) continue;
      auto insert = c->Prepare("INSERT INTO evaluation_stats (evaluation_id, feature_id, count, "
                               "mean, m2, cycle_count, cycle_mean) VALUES (?, ?, ?, ?, ?, ?, ?)");
      insert->Bind(1, row.first).Bind(2, casebase.performance_ids[i]).Bind(3, f.count);
      insert->Bind(4, f.mean).Bind(5, f.m2).Bind(6, f.cycle_count).Bind(7, f.cycle_mean);
      EXPECT_TRUE(insert->Run().ok());
    }
  }
  EXPECT_TRUE(scope->Commit().ok());
  EXPECT_EQ(*c->QueryInt("PRAGMA user_version"), 1);
  return evaluations;
}

// Experiences of two sources with missing state values, missing performance features, cycle
// stds not given, and doubles that text would not carry exactly.
std::vector<Experience> VersionOneExperiences(const std::string& source, std::uint64_t seed) {
  std::vector<Experience> out = RandomExperiences(seed, 30, source + "-", source);
  std::int64_t time = 1765600000000;
  for (std::size_t k = 0; k < out.size(); ++k) {
    Experience& e = out[k];
    e.origin = k % 5 == 0 ? "11111111-2222-4333-8444-555555555555" : kUuid;
    e.committed_at_ms = time + static_cast<std::int64_t>(k);
    if (k % 3 == 0) e.state[k % e.state.size()] = kAbsent;
    if (k % 4 == 1) e.performance[k % e.performance.size()].std = kAbsent;
    if (k % 7 == 2) e.performance[(k + 1) % e.performance.size()] = PerformanceValue{};
    if (k % 6 == 5) e.outcome = Outcome::kFailure;
    e.performance[0].mean = 0.1 + 0.2 + static_cast<double>(k) * 1e-17;  // 0.30000000000000004
    e.state[1] = k % 2 == 0 ? e.state[1] : std::nextafter(e.state[1], 1e9);
    if (k == 4) e.performance[1].std = 4.9406564584124654e-324;  // the smallest subnormal
  }
  return out;
}

TEST(MigrationTest, AVersionOneLibraryMigratesBitForBit) {
  TempDir dir;
  std::string path = dir.File("v1.db");
  std::vector<Experience> all = VersionOneExperiences("keep", 11);
  std::vector<Experience> forgotten = VersionOneExperiences("drop", 12);
  std::vector<Experience> kept = all;
  // Interleaved in id order: the fold order Forget must reproduce.
  std::vector<Experience> written;
  for (std::size_t k = 0; k < all.size(); ++k) {
    written.push_back(all[k]);
    written.push_back(forgotten[k]);
  }
  std::map<std::string, EvaluationStats> written_stats = WriteVersionOneLibrary(path, written);

  // Read-only opens of version 1 are refused (migrating needs a write); the file is unchanged.
  std::string bytes = ReadFile(path);
  {
    OpenOptions options;
    options.read_only = true;
    auto store = OpenStore(path, options);
    ASSERT_FALSE(store.ok());
    EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(store.status().message(),
              path + " has schema version 1 and needs migrating to " +
                  std::to_string(LatestSchemaVersion()) +
                  ": open it for writing once (any bblib write command)");
  }
  EXPECT_EQ(ReadFile(path), bytes);

  std::vector<Experience> sorted = written;
  std::sort(sorted.begin(), sorted.end(), [](const Experience& a, const Experience& b) {
    return std::tie(a.origin, a.experience_id) < std::tie(b.origin, b.experience_id);
  });
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    EXPECT_EQ(store->schema_version(), 3);
    auto content = store->Read("hexapod");
    ASSERT_TRUE(content.ok()) << content.status().ToString();
    const auto& experiences = content->casebases.at(0).experiences;
    ASSERT_EQ(experiences.size(), sorted.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      EXPECT_EQ(experiences[i].experience_id, sorted[i].experience_id);
      ExpectSameExperience(sorted[i], experiences[i]);
    }
    // The evaluations moved bit for bit (migration 0003).
    auto evaluations = store->ListEvaluations("hexapod", {});
    ASSERT_TRUE(evaluations.ok()) << evaluations.status().ToString();
    ASSERT_EQ(evaluations->size(), written_stats.size());
    for (const EvaluationRecord& record : *evaluations) {
      std::string key = record.configuration + "|" +
                        record.context.Key(ReferenceHexapodSchema()) + "|" + record.setup;
      ASSERT_TRUE(written_stats.count(key)) << key;
      EXPECT_EQ(record.stats, written_stats[key]) << key;
    }
    // The digests moved unchanged: recording the complete ones again finds duplicates.
    std::vector<Experience> complete;
    for (const Experience& e : all) {
      bool whole = true;
      for (double v : e.state) whole = whole && !std::isnan(v);
      for (const auto& p : e.performance) whole = whole && !std::isnan(p.mean);
      if (whole && e.origin == kUuid) complete.push_back(e);
    }
    ASSERT_FALSE(complete.empty());
    auto again = store->RecordExperiences("hexapod", complete);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    EXPECT_EQ(again->stored, 0);
    EXPECT_EQ(again->duplicates, static_cast<std::int64_t>(complete.size()));
  }
  // The old tables are gone, in the same file.
  {
    auto opened = Connection::Open(path, SQLITE_OPEN_READONLY, path);
    ASSERT_TRUE(opened.ok());
    EXPECT_EQ(*(*opened)->QueryInt("SELECT count(*) FROM sqlite_schema WHERE name IN "
                                   "('experience_state', 'experience_performance', "
                                   "'evaluation_stats')"),
              0);
    EXPECT_EQ((*(*opened)->QueryTexts("PRAGMA integrity_check")).at(0), "ok");
  }
  // Forget recomputes from the BLOBs: exactly the fold of the kept experiences, bit for bit.
  std::map<std::string, EvaluationStats> expected;
  {
    TempDir other;
    expected = WriteVersionOneLibrary(other.File("kept.db"), kept);
  }
  {
    auto store = MustOpen(path);
    ASSERT_NE(store, nullptr);
    auto report = store->Forget("hexapod", "drop");
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    EXPECT_EQ(report->experiences_removed, static_cast<std::int64_t>(forgotten.size()));
  }
  OpenOptions read_only;
  read_only.read_only = true;
  auto store = MustOpen(path, read_only);
  ASSERT_NE(store, nullptr);
  auto evaluations = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  Schema schema = ReferenceHexapodSchema();
  ASSERT_EQ(evaluations->size(), expected.size());
  for (const EvaluationRecord& record : *evaluations) {
    std::string key = record.configuration + "|" + record.context.Key(schema) + "|" + record.setup;
    ASSERT_TRUE(expected.count(key)) << key;
    EXPECT_EQ(record.stats, expected[key]) << key;  // == on every double
  }
}

}  // namespace
}  // namespace bblib::testing
