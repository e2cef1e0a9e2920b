// Apply (import and merge): contributions copied by key, pooled exactly, names by content with
// the rename rule, schema checks; every refusal changes nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "core/context.h"
#include "core/sha256.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

class ApplyTest : public StoreTest {};

LibraryContent MustRead(Store& store) {
  auto content = store.Read("");
  EXPECT_TRUE(content.ok()) << content.status().ToString();
  return content.ok() ? *content : LibraryContent{};
}

Aggregate MakeAggregate(const std::string& digest_seed, std::int64_t n, double mean, double std) {
  Schema schema = ReferenceHexapodSchema();
  Aggregate a;
  a.digest = Sha256Hex(digest_seed);
  a.configuration = "c1";
  a.setup = "sim";
  a.source = "paper";
  a.context.bins.assign(schema.state.size(), 0);
  a.stats.n = n;
  a.stats.features.resize(schema.performance.size());
  a.stats.features[0] = FeatureStats::FromAggregate(n, mean, std, 0.5);
  return a;
}

TEST_P(ApplyTest, ApplyingTheSameContentTwiceCountsNothingTwice) {
  auto a = MustOpen(Location("a.db"));
  Populate(*a);
  ASSERT_TRUE(a->RecordExperiences("hexapod", RandomExperiences(21, 50, "e", "op1")).ok());
  LibraryContent content = MustRead(*a);
  auto out = MustOpen(Location("out.db"));
  auto first = out->Apply(content);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->behaviors_added, 3);
  EXPECT_EQ(first->configurations_added, 3);
  EXPECT_EQ(first->experiences_added, 50);
  EXPECT_EQ(first->duplicates, 0);
  EXPECT_GT(first->contexts_added, 0);
  EXPECT_EQ(first->evaluations_added, static_cast<std::int64_t>(first->evaluations.size()));
  std::string after_first = Dump(*out);
  auto second = out->Apply(content);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->behaviors_added + second->configurations_added + second->experiences_added +
                second->contexts_added + second->evaluations_added,
            0);
  EXPECT_EQ(second->duplicates, 50);
  EXPECT_EQ(Dump(*out), after_first);
  // The copy keeps the origin (library a) of every experience.
  LibraryContent copied = MustRead(*out);
  for (const auto& e : copied.casebases[0].experiences) EXPECT_EQ(e.origin, a->uuid());
}

// B and C both start from A's content, then record their own; OUT = B + C.
TEST_P(ApplyTest, MergingABWithACCountsAOnceAndPoolsExactly) {
  auto a = MustOpen(Location("a.db"));
  Populate(*a);
  auto from_a = RandomExperiences(31, 30, "a", "op1");
  ASSERT_TRUE(a->RecordExperiences("hexapod", from_a).ok());
  LibraryContent with_aggregate = MustRead(*a);
  Aggregate paper = MakeAggregate("paper entry 1", 53, 45, 3);
  with_aggregate.casebases[0].aggregates.push_back(paper);
  ASSERT_TRUE(a->Apply(with_aggregate).ok());
  LibraryContent content_a = MustRead(*a);

  auto b = MustOpen(Location("b.db"));
  ASSERT_TRUE(b->Apply(content_a).ok());
  auto from_b = RandomExperiences(32, 40, "b", "op2");
  ASSERT_TRUE(b->RecordExperiences("hexapod", from_b).ok());
  auto c = MustOpen(Location("c.db"));
  ASSERT_TRUE(c->Apply(content_a).ok());
  auto from_c = RandomExperiences(33, 20, "b", "op3");  // same ids as B's, other origin
  ASSERT_TRUE(c->RecordExperiences("hexapod", from_c).ok());

  auto out = MustOpen(Location("out.db"));
  auto ab = out->Apply(MustRead(*b));
  ASSERT_TRUE(ab.ok()) << ab.status().ToString();
  EXPECT_EQ(ab->experiences_added, 70);
  EXPECT_EQ(ab->aggregates_added, 1);
  auto ac = out->Apply(MustRead(*c));
  ASSERT_TRUE(ac.ok()) << ac.status().ToString();
  EXPECT_EQ(ac->experiences_added, 20);
  EXPECT_EQ(ac->aggregates_added, 0);
  EXPECT_EQ(ac->duplicates, 31);  // A's 30 experiences and its aggregate
  EXPECT_EQ(ac->behaviors_added + ac->configurations_added, 0);
  auto counts = out->Count("hexapod");
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(counts->experiences, 90);
  EXPECT_EQ(counts->aggregates, 1);

  // Direct computation over every distinct contribution.
  Schema schema = ReferenceHexapodSchema();
  std::vector<Experience> all = from_a;
  all.insert(all.end(), from_b.begin(), from_b.end());
  all.insert(all.end(), from_c.begin(), from_c.end());
  auto reference = TwoPass(schema, all);
  std::string aggregate_key = "c1|" + paper.context.Key(schema) + "|sim";
  auto evaluations = out->ListEvaluations("hexapod", {});
  ASSERT_TRUE(evaluations.ok());
  std::size_t expected_size = reference.size() + (reference.count(aggregate_key) ? 0 : 1);
  ASSERT_EQ(evaluations->size(), expected_size);
  for (const auto& record : *evaluations) {
    std::string key = EvaluationKeyOf(schema, record);
    ReferenceStats r = reference[key];
    if (key == aggregate_key) {
      // Pool the aggregate directly: mean = (sum x + n_a mean_a) / n, m2 = sum (x - mean)^2 +
      // n_a (std_a^2 + (mean_a - mean)^2).
      double sum = r.mean.empty() ? 0 : r.mean[0] * static_cast<double>(r.count[0]);
      std::int64_t count = (r.count.empty() ? 0 : r.count[0]) + paper.stats.n;
      double mean = (sum + 53 * 45.0) / static_cast<double>(count);
      double m2 = 53 * (9.0 + (45.0 - mean) * (45.0 - mean));
      for (const auto& e : all) {
        if (key == "c1|" + Context::Discretize(schema, e.state).Key(schema) + "|" + e.setup) {
          m2 += (e.performance[0].mean - mean) * (e.performance[0].mean - mean);
        }
      }
      EXPECT_EQ(record.stats.n, r.n + 53);
      EXPECT_EQ(record.stats.features[0].count, count);
      EXPECT_NEAR(record.stats.features[0].mean, mean, 1e-9 * std::fabs(mean));
      EXPECT_NEAR(record.stats.features[0].m2, m2, 1e-9 * m2);
      continue;
    }
    EXPECT_EQ(record.stats.n, r.n) << key;
    EXPECT_EQ(record.stats.failures, r.failures) << key;
    for (std::size_t i = 0; i < schema.performance.size(); ++i) {
      EXPECT_EQ(record.stats.features[i].count, r.count[i]);
      EXPECT_NEAR(record.stats.features[i].mean, r.mean[i], 1e-9 * std::max(1.0, std::fabs(r.mean[i])));
      EXPECT_NEAR(record.stats.features[i].m2, r.m2[i], 1e-9 * std::max(1.0, r.m2[i]));
    }
  }
}

TEST_P(ApplyTest, ClashingNamesAreRenamedAndKnownContentGetsAnAlias) {
  auto out = MustOpen(Location("out.db"));
  Populate(*out);
  CaseBaseContent incoming;
  incoming.schema = ReferenceHexapodSchema();
  Behavior other = ParameterBehavior("b1", 99);  // b1 with other content
  Behavior same = ParameterBehavior("fast", 40);  // b1's content under another name
  incoming.behaviors = {other, same};
  incoming.configurations = {Config("c1", "b1")};  // resolves to the incoming b1 first
  auto experience = RandomExperiences(41, 1, "x", "op9");
  incoming.experiences = experience;
  incoming.experiences[0].configuration = "c1";
  LibraryContent content;
  content.casebases = {incoming};
  auto report = out->Apply(content);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  std::string b_renamed = RenamedName("b1", other.Hash());
  ASSERT_EQ(report->renames.size(), 2u);
  EXPECT_EQ(report->renames[0], "hexapod: behavior b1 -> " + b_renamed);
  std::string c_renamed = report->renames[1].substr(report->renames[1].find("-> ") + 3);
  EXPECT_EQ(report->renames[1], "hexapod: configuration c1 -> " + c_renamed);
  EXPECT_EQ(c_renamed.rfind("c1~", 0), 0u);
  auto spec = out->GetConfiguration("hexapod", c_renamed);
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->behaviors[0].first, b_renamed);
  auto original = out->GetConfiguration("hexapod", "c1");
  ASSERT_TRUE(original.ok());
  EXPECT_EQ(original->behaviors[0].first, "b1");
  auto alias = out->GetBehavior("hexapod", "fast");
  ASSERT_TRUE(alias.ok());
  EXPECT_EQ(alias->name, "b1");
  EXPECT_EQ(alias->aliases, std::vector<std::string>{"fast"});
  EXPECT_EQ(report->behaviors_added, 1);
  // The experience went to the incoming (renamed) configuration.
  ASSERT_EQ(report->evaluations.size(), 1u);
  EXPECT_EQ(report->evaluations[0].configuration, c_renamed);
  // Over HTTP the same clash is a conflict.
  auto refused = out->PutBehavior("hexapod", other, NamePolicy::kConflict);
  EXPECT_EQ(refused.status().code(), StatusCode::kConflict);
  EXPECT_EQ(refused.status().message(), "behavior 'b1' already exists with other content");
}

TEST_P(ApplyTest, RefusalsChangeNothing) {
  auto out = MustOpen(Location("out.db"));
  Populate(*out);
  ASSERT_TRUE(out->RecordExperiences("hexapod", RandomExperiences(51, 10, "e", "op1")).ok());
  Aggregate paper = MakeAggregate("entry", 10, 5, 1);
  LibraryContent good;
  good.casebases.push_back({ReferenceHexapodSchema(), {}, {}, {}, {paper}});
  ASSERT_TRUE(out->Apply(good).ok());
  std::string before = Dump(*out);

  // A schema that differs from the library's.
  LibraryContent mismatch = good;
  mismatch.casebases[0].schema.state[0].step = 0.05;
  mismatch.casebases[0].experiences = RandomExperiences(52, 3, "n", "op2");
  auto result = out->Apply(mismatch);
  EXPECT_EQ(result.status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(result.status().message(),
            "case base 'hexapod' exists with another schema (library vs incoming): state "
            "feature 0: step_hazard [m] -0.3..0.3 step 0.02 weight 1 vs step_hazard [m] "
            "-0.3..0.3 step 0.05 weight 1");
  EXPECT_EQ(Dump(*out), before);

  // A configuration naming a behavior neither the content nor the library has; a new case
  // base before it must not stay either.
  LibraryContent missing;
  Schema other = ReferenceHexapodSchema();
  other.name = "pentapod";
  missing.casebases.push_back({other, {}, {}, {}, {}});
  missing.casebases.push_back({ReferenceHexapodSchema(), {ParameterBehavior("b9", 10)},
                               {Config("c9", "b9"), Config("cx", "ghost")}, {}, {}});
  result = out->Apply(missing);
  EXPECT_EQ(result.status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(result.status().message(),
            "case base 'hexapod': configuration 'cx': configuration 'cx' names unknown "
            "behavior 'ghost'");
  EXPECT_EQ(result.status().details().at("index"), "1");
  EXPECT_EQ(Dump(*out), before);

  // An experience whose configuration is unknown, after good ones.
  LibraryContent unknown = good;
  unknown.casebases[0].aggregates.clear();
  unknown.casebases[0].experiences = RandomExperiences(53, 4, "u", "op2");
  unknown.casebases[0].experiences[2].configuration = "c404";
  result = out->Apply(unknown);
  EXPECT_EQ(result.status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(result.status().message(), "case base 'hexapod': unknown configuration 'c404'");
  EXPECT_EQ(result.status().details().at("index"), "2");
  EXPECT_EQ(Dump(*out), before);

  // A known aggregate digest with other content.
  LibraryContent changed = good;
  changed.casebases[0].aggregates[0].stats.features[0].mean += 1;
  result = out->Apply(changed);
  EXPECT_EQ(result.status().code(), StatusCode::kConflict);
  EXPECT_EQ(result.status().message(),
            "aggregate " + paper.digest.substr(0, 12) + " (index 0) is already stored with other "
            "content");
  EXPECT_EQ(Dump(*out), before);
}

BBLIB_STORE_TEST_SUITE(ApplyTest);

}  // namespace
}  // namespace bblib::testing
