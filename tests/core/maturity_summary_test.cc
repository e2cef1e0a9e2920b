// The maturity summary on a small hand-made library: counts per setup and source, confidence,
// sim-only share, action gaps, the most visited contexts, and the filters. Every expected value
// is computed by hand in the comments.
#include "core/maturity_summary.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bblib {
namespace {

// velocity_x, velocity_y, turn_rate as given; every other performance feature 1.
Experience Exp(const std::string& id, const std::string& configuration, const std::string& setup,
               const std::string& source, std::vector<double> state, double vx, double vy,
               double turn, bool failed = false) {
  Experience e;
  e.experience_id = id;
  e.origin = "lib";
  e.configuration = configuration;
  e.setup = setup;
  e.source = source;
  e.outcome = failed ? Outcome::kFailure : Outcome::kOk;
  e.state = std::move(state);
  e.performance.assign(10, PerformanceValue{1.0, kAbsent});
  e.performance[0].mean = vx;
  e.performance[1].mean = vy;
  e.performance[2].mean = turn;
  e.committed_at_ms = 1000 + static_cast<std::int64_t>(id.back());
  return e;
}

// The library of the tests below. Bins: step_hazard 0 -> 15, 0.1 -> 20; slope_x 0 -> 8, 5 -> 9;
// slope_y 0 -> 8; roughness 0 -> 0, 0.5 -> 5.
//   ctx0 = {0,0,0,0}: walk/sim (e1 vx 50, e2 vx 70), walk/real (e3 vx 40)
//   ctx1 = {0,5,0,0}: turn/sim (e4 turn rate 5, failed)
//   ctx2 = {0.1,5,0,0.5}: back/sim:ode (aggregate n 3, vx mean -30, std 6, 1 failure)
CaseBaseContent Library() {
  CaseBaseContent c;
  c.schema = ReferenceHexapodSchema();
  c.experiences = {Exp("e1", "walk", "sim", "op1", {0, 0, 0, 0}, 50, 0, 0),
                   Exp("e2", "walk", "sim", "op1", {0, 0, 0, 0}, 70, 0, 0),
                   Exp("e3", "walk", "real", "op2", {0, 0, 0, 0}, 40, 0, 0),
                   Exp("e4", "turn", "sim", "op2", {0, 5, 0, 0}, 0, 0, 5, true)};
  Aggregate a;
  a.digest = std::string(64, 'a');
  a.configuration = "back";
  a.setup = "sim:ode";
  a.source = "import";
  a.context = Context::Discretize(c.schema, {0.1, 5, 0, 0.5});
  a.stats.n = 3;
  a.stats.failures = 1;
  a.stats.features.resize(10);
  a.stats.features[0] = FeatureStats::FromAggregate(3, -30, 6, 1);
  a.committed_at_ms = 2000;
  c.aggregates = {a};
  return c;
}

const GroupCounts& Group(const std::vector<GroupCounts>& groups, const std::string& name) {
  for (const auto& g : groups) {
    if (g.name == name) return g;
  }
  ADD_FAILURE() << "no group " << name;
  return groups.front();
}

const ActionGap& Gap(const MaturitySummary& s, const std::string& direction) {
  for (const auto& g : s.gaps) {
    if (g.direction == direction) return g;
  }
  ADD_FAILURE() << "no direction " << direction;
  return s.gaps.front();
}

TEST(MaturitySummaryTest, PoolsContributionsIntoEvaluations) {
  CaseBaseContent c = Library();
  auto evals = PoolEvaluations(c);
  ASSERT_EQ(evals.size(), 4u);  // sorted by (configuration, context, setup)
  EXPECT_EQ(evals[0].configuration, "back");
  EXPECT_EQ(evals[0].stats.n, 3);
  EXPECT_EQ(evals[2].configuration, "walk");
  EXPECT_EQ(evals[2].setup, "real");
  EXPECT_EQ(evals[3].setup, "sim");
  EXPECT_EQ(evals[3].stats.n, 2);
  EXPECT_DOUBLE_EQ(evals[3].stats.features[0].mean, 60);
  EXPECT_DOUBLE_EQ(evals[3].stats.features[0].Std(), 10);  // population std of {50, 70}
}

TEST(MaturitySummaryTest, CountsPerSetupAndSource) {
  CaseBaseContent c = Library();
  MaturitySummary s = ComputeSummary(c.schema, PoolEvaluations(c), &c, {});
  ASSERT_EQ(s.setups.size(), 3u);
  const auto& sim = Group(s.setups, "sim");
  EXPECT_EQ(sim.experiences, 3);  // e1 e2 e4
  EXPECT_EQ(sim.contributions, 3);
  EXPECT_EQ(sim.failures, 1);     // e4
  EXPECT_EQ(sim.evaluations, 2);  // walk/ctx0, turn/ctx1
  EXPECT_EQ(sim.contexts, 2);
  const auto& ode = Group(s.setups, "sim:ode");
  EXPECT_EQ(ode.experiences, 0);
  EXPECT_EQ(ode.aggregates, 1);
  EXPECT_EQ(ode.contributions, 3);
  EXPECT_EQ(ode.failures, 1);
  EXPECT_EQ(Group(s.setups, "real").contributions, 1);
  ASSERT_EQ(s.sources.size(), 3u);
  const auto& op2 = Group(s.sources, "op2");
  EXPECT_EQ(op2.experiences, 2);  // e3 e4
  EXPECT_EQ(op2.evaluations, 2);  // walk/ctx0/real, turn/ctx1/sim
  EXPECT_EQ(op2.contexts, 2);
  EXPECT_EQ(op2.failures, 1);
  EXPECT_EQ(Group(s.sources, "op1").evaluations, 1);
  EXPECT_EQ(Group(s.sources, "import").contributions, 3);
}

TEST(MaturitySummaryTest, ConfidenceAndSimOnlyShare) {
  CaseBaseContent c = Library();
  SummaryOptions options;
  options.min_n = 2;
  MaturitySummary s = ComputeSummary(c.schema, PoolEvaluations(c), &c, options);
  EXPECT_EQ(s.confidence.evaluations, 4);
  EXPECT_EQ(s.confidence.low_n, 2);  // walk/real and turn/sim have n = 1
  // velocity_x: SE = 10 / sqrt(2) (walk/sim) and 6 / sqrt(3) (back); n = 1 ones left out.
  const FeatureConfidence& vx = s.confidence.features[0];
  EXPECT_EQ(vx.count, 2);
  double a = 10 / std::sqrt(2.0), b = 6 / std::sqrt(3.0);
  EXPECT_NEAR(vx.max_se, a, 1e-12);
  EXPECT_NEAR(vx.median_se, (a + b) / 2, 1e-12);
  EXPECT_NEAR(vx.mean_se, (a + b) / 2, 1e-12);
  // turn_rate: only walk/sim has two contributions (both 0): SE 0.
  EXPECT_EQ(s.confidence.features[2].count, 1);
  EXPECT_DOUBLE_EQ(s.confidence.features[2].max_se, 0);
  // ctx0 has a real evaluation; ctx1 and ctx2 are known from simulation only.
  EXPECT_EQ(s.sim.contexts, 3);
  EXPECT_EQ(s.sim.with_real, 1);
  EXPECT_EQ(s.sim.sim_only, 2);
  EXPECT_DOUBLE_EQ(s.sim.share(), 2.0 / 3);
  options.min_n = 5;
  EXPECT_EQ(ComputeSummary(c.schema, PoolEvaluations(c), &c, options).confidence.low_n, 4);
}

TEST(MaturitySummaryTest, ActionGapsFromActionMeans) {
  CaseBaseContent c = Library();
  MaturitySummary s = ComputeSummary(c.schema, PoolEvaluations(c), &c, {});
  // Thresholds at 10 % of the ranges: velocity_x +-20 mm/s, velocity_y +-20, turn_rate +-2.
  const ActionGap& forward = Gap(s, "forward");
  EXPECT_DOUBLE_EQ(forward.threshold, 20);
  EXPECT_EQ(forward.configurations, 1);  // walk (60 and 40)
  EXPECT_EQ(forward.examples, std::vector<std::string>{"walk"});
  EXPECT_FALSE(forward.gap());
  const ActionGap& backward = Gap(s, "backward");
  EXPECT_DOUBLE_EQ(backward.threshold, -20);
  EXPECT_EQ(backward.examples, std::vector<std::string>{"back"});  // -30
  EXPECT_DOUBLE_EQ(backward.extreme, -30);
  EXPECT_EQ(Gap(s, "turn_left").examples, std::vector<std::string>{"turn"});  // 5 >= 2
  EXPECT_TRUE(Gap(s, "turn_right").gap());
  EXPECT_TRUE(Gap(s, "sideways_left").gap());
  EXPECT_TRUE(Gap(s, "sideways_right").gap());
  EXPECT_DOUBLE_EQ(Gap(s, "sideways_right").extreme, 0);
  // A mean just short of the threshold does not count: turn rate 1.9 < 2.
  c.experiences[3].performance[2].mean = 1.9;
  EXPECT_TRUE(Gap(ComputeSummary(c.schema, PoolEvaluations(c), &c, {}), "turn_left").gap());
}

TEST(MaturitySummaryTest, GapsOutsideTheSchemaRangeOrFeaturesAreNotGaps) {
  CaseBaseContent c = Library();
  c.schema.performance[0].min = 0;  // velocity_x in [0, 200]: backward is out of range
  c.schema.performance.erase(c.schema.performance.begin() + 2);  // no turn_rate
  for (auto& e : c.experiences) e.performance.erase(e.performance.begin() + 2);
  c.aggregates[0].stats.features.erase(c.aggregates[0].stats.features.begin() + 2);
  MaturitySummary s = ComputeSummary(c.schema, PoolEvaluations(c), &c, {});
  EXPECT_FALSE(Gap(s, "backward").in_range);
  EXPECT_FALSE(Gap(s, "backward").gap());
  EXPECT_FALSE(Gap(s, "turn_left").known);
  EXPECT_FALSE(Gap(s, "turn_left").gap());
  EXPECT_TRUE(Gap(s, "sideways_left").gap());
}

TEST(MaturitySummaryTest, MostVisitedContextsByContributions) {
  CaseBaseContent c = Library();
  SummaryOptions options;
  options.top_contexts = 2;
  MaturitySummary s = ComputeSummary(c.schema, PoolEvaluations(c), &c, options);
  ASSERT_EQ(s.top_contexts.size(), 2u);
  // ctx0 and ctx2 both have 3 contributions; ctx0's bins sort first.
  EXPECT_EQ(s.top_contexts[0].key, "roughness=0;slope_x=8;slope_y=8;step_hazard=15");
  EXPECT_EQ(s.top_contexts[0].contributions, 3);
  EXPECT_EQ(s.top_contexts[0].evaluations, 2);
  EXPECT_EQ(s.top_contexts[0].configurations, 1);
  EXPECT_TRUE(s.top_contexts[0].real);
  EXPECT_EQ(s.top_contexts[1].key, "roughness=5;slope_x=9;slope_y=8;step_hazard=20");
  EXPECT_FALSE(s.top_contexts[1].real);
}

TEST(MaturitySummaryTest, FiltersBySetupAndSource) {
  CaseBaseContent c = Library();
  MaturityFilter by_source{"", "op2"};
  StatsReport r = BuildStatsReport(c.schema, {}, &c, {}, by_source, {});
  ASSERT_EQ(r.evaluations.size(), 2u);  // walk/real, turn/sim
  EXPECT_EQ(r.selection.experiences, 2);
  EXPECT_EQ(r.selection.contexts, 2);
  EXPECT_EQ(r.selection.failures, 1);
  EXPECT_TRUE(Gap(r.summary, "backward").gap());  // only "back" went backwards, from "import"
  EXPECT_FALSE(Gap(r.summary, "forward").gap());
  ASSERT_EQ(r.growth.size(), 2u);
  EXPECT_EQ(r.growth.back().contexts, 2);
  // sim admits sim:ode.
  CaseBaseContent sim = FilterContent(c, {"sim", ""});
  EXPECT_EQ(sim.experiences.size(), 3u);
  EXPECT_EQ(sim.aggregates.size(), 1u);
  CaseBaseContent both = FilterContent(c, {"sim", "op2"});
  ASSERT_EQ(both.experiences.size(), 1u);
  EXPECT_EQ(both.experiences[0].experience_id, "e4");
  // Without contributions (a server's evaluations): counts per setup from the evaluations.
  StatsReport remote = BuildStatsReport(c.schema, {}, nullptr, PoolEvaluations(c), {}, {});
  EXPECT_TRUE(remote.summary.sources.empty());
  EXPECT_EQ(Group(remote.summary.setups, "sim:ode").contributions, 3);
  EXPECT_EQ(Group(remote.summary.setups, "sim:ode").experiences, 0);
  EXPECT_TRUE(remote.growth.empty());
}

}  // namespace
}  // namespace bblib
