// Small cases computed by hand (the paper's example evaluation among them), invariants of the
// similarity, and the request checks.
#include <gtest/gtest.h>

#include <cmath>

#include "query/engine.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

const Schema kSchema = ReferenceHexapodSchema();

std::size_t State(const char* name) { return static_cast<std::size_t>(kSchema.FindState(name)); }
std::size_t Perf(const char* name) {
  return static_cast<std::size_t>(kSchema.FindPerformance(name));
}

// A small library over the reference schema, built up by the tests.
struct Library {
  std::vector<Behavior> behaviors;
  std::vector<ConfigurationSpec> configurations;
  std::vector<EvaluationRecord> evaluations;

  void AddConfiguration(const std::string& name, double speed_x, const std::string& topology = "") {
    Behavior behavior;
    behavior.name = name + "_pattern";
    behavior.parameters = {{"walking_speed.SpeedX", speed_x}, {"posture.BodyHeight", 0.25}};
    behaviors.push_back(behavior);
    ConfigurationSpec spec;
    spec.name = name;
    spec.topology = topology;
    spec.behaviors = {{behavior.name, 1}};
    configurations.push_back(spec);
  }
  // An evaluation at raw state values with {feature: (mean, std)}.
  EvaluationRecord& AddEvaluation(const std::string& config, const std::string& setup,
                                  std::vector<double> state, std::int64_t n,
                                  const std::vector<std::pair<const char*, std::pair<double, double>>>&
                                      performance,
                                  std::int64_t failures = 0) {
    EvaluationRecord record;
    record.configuration = config;
    record.setup = setup;
    record.context = Context::Discretize(kSchema, state);
    record.stats.n = n;
    record.stats.failures = failures;
    record.stats.features.resize(kSchema.performance.size());
    for (const auto& [name, value] : performance) {
      record.stats.features[Perf(name)] = FeatureStats::FromAggregate(n, value.first, value.second, 0);
    }
    evaluations.push_back(record);
    return evaluations.back();
  }
  std::shared_ptr<const query::Snapshot> Snapshot() const {
    auto snapshot = query::Snapshot::Build(kSchema, configurations, behaviors, evaluations);
    EXPECT_TRUE(snapshot.ok()) << snapshot.status().ToString();
    return *snapshot;
  }
};

Answer Query(const Library& lib, const QueryRequest& request) {
  auto answer = query::Retrieve(*lib.Snapshot(), request);
  EXPECT_TRUE(answer.ok()) << answer.status().ToString();
  return answer.ok() ? *answer : Answer{};
}

// The SPEC section 5 query body.
QueryRequest SpecQuery() {
  QueryRequest q;
  q.state = {{State("step_hazard"), 0.1, 1}, {State("slope_x"), 5, 0.5},
             {State("slope_y"), 0, 1}, {State("roughness"), 0.2, 1}};
  q.task = {{Perf("velocity_x"), 150.0, 0.8}, {Perf("turn_rate"), 0.0, 1},
            {Perf("velocity_y"), 0.0, 0.2}, {Perf("dsa"), std::nullopt, 0.1},
            {Perf("epd"), std::nullopt, 0.1}};
  q.seed = 7;
  return q;
}

// The paper's configuration evaluation (SPEC section 2): real, 53 evaluations, no dsa.
Library PaperLibrary() {
  Library lib;
  lib.AddConfiguration("planar_rigid_test3", 50);
  lib.AddEvaluation("planar_rigid_test3", "real", {0.0, 0, 0, 0.1}, 53,
                    {{"velocity_x", {45, 3}}, {"velocity_y", {5, 1}}, {"turn_rate", {0, 0}},
                     {"body_height", {250, 0}}, {"body_width", {890, 0}}, {"ssm", {145, 0}},
                     {"epd", {0.73, 0.1}}, {"power", {119, 7}}});
  return lib;
}

TEST(HandComputedTest, PaperExampleEvaluation) {
  // State, normalized: step_hazard (0.1+0.3)/0.6 vs bin center 0.0 -> 0.5: d^2 = 1/36;
  // slope_x 45/80 vs 0.5: d^2 = 0.0625^2 (weight 0.5); slope_y 0; roughness 0.2 vs 0.1: 0.01.
  const double state = 1 - (1.0 / 36 + 0.5 * 0.0625 * 0.0625 + 0.01) / 3.5;
  // Task: velocity_x 350/400 vs 245/400 (w 0.8); turn_rate 0; velocity_y 0.5 vs 0.5125 (w 0.2);
  // dsa targets its max (1) and the evaluation lacks it: error 1 (safe) or 0 (curious) (w 0.1);
  // epd targets its min (0) vs 0.73/2 (w 0.1).
  const double common = 0.8 * 0.2625 * 0.2625 + 0.2 * 0.0125 * 0.0125 + 0.1 * 0.365 * 0.365;
  const double task_safe = 1 - (common + 0.1) / 2.2;
  const double task_curious = 1 - common / 2.2;

  Library lib = PaperLibrary();
  QueryRequest q = SpecQuery();
  Answer answer = Query(lib, q);
  ASSERT_TRUE(answer.choice);
  EXPECT_EQ(*answer.choice->configuration, "planar_rigid_test3");
  EXPECT_EQ(answer.choice->parameters.at("walking_speed.SpeedX"), 50);
  ASSERT_EQ(answer.candidates.size(), 1u);
  EXPECT_NEAR(answer.candidates[0].state_similarity, state, 1e-12);
  EXPECT_NEAR(answer.candidates[0].task_similarity, task_safe, 1e-12);
  EXPECT_NEAR(answer.similarity, state * task_safe, 1e-12);
  EXPECT_EQ(answer.candidates[0].evaluation.n, 53);
  EXPECT_EQ(answer.candidates[0].evaluation.setup, "real");

  // Predicted: std = sqrt(m2 / n) gives back the file's std; dsa and body_vibration absent.
  ASSERT_EQ(answer.predicted.size(), 8u);
  EXPECT_EQ(answer.predicted[0].feature, Perf("velocity_x"));
  EXPECT_EQ(answer.predicted[0].mean, 45);
  EXPECT_NEAR(answer.predicted[0].std, 3, 1e-12);
  EXPECT_EQ(answer.predicted[0].unit, "mm/s");

  // Explain: contributions add up to 1 - Sim^State and 1 - Sim^Task.
  double sum = 0;
  for (const auto& t : answer.explain_state) sum += t.contribution;
  EXPECT_NEAR(sum, 1 - state, 1e-12);
  sum = 0;
  for (const auto& t : answer.explain_task) sum += t.contribution;
  EXPECT_NEAR(sum, 1 - task_safe, 1e-12);
  EXPECT_EQ(answer.explain_task[3].feature, Perf("dsa"));
  EXPECT_EQ(answer.explain_task[3].squared_error, 1);

  q.missing = MissingPolicy::kCurious;
  answer = Query(lib, q);
  EXPECT_NEAR(answer.candidates[0].task_similarity, task_curious, 1e-12);
}

TEST(HandComputedTest, TieBreakGoesToLargerNThenSmallerContextThenSetupName) {
  Library lib;
  lib.AddConfiguration("a", 10);
  // The query weighs only slope_x, so roughness does not separate the evaluations.
  lib.AddEvaluation("a", "sim", {0, 0, 0, 0.2}, 10, {{"velocity_x", {10, 0}}});
  lib.AddEvaluation("a", "sim", {0, 0, 0, 0.5}, 20, {{"velocity_x", {20, 0}}});
  QueryRequest q;
  q.state = {{State("slope_x"), 0, 1}};
  q.task = {{Perf("velocity_x"), 20.0, 1}};
  Answer answer = Query(lib, q);
  ASSERT_EQ(answer.candidates.size(), 1u);
  EXPECT_EQ(answer.candidates[0].evaluation.n, 20);  // larger n
  EXPECT_EQ(answer.candidates[0].task_similarity, 1);

  lib.evaluations[1].stats.n = 10;
  answer = Query(lib, q);
  EXPECT_EQ(answer.candidates[0].evaluation.context[State("roughness")], 2);  // smaller context

  lib.evaluations[1].context = lib.evaluations[0].context;
  lib.evaluations[1].setup = "sim:ode";
  lib.evaluations[0].setup = "sim:z";
  answer = Query(lib, q);
  EXPECT_EQ(answer.candidates[0].evaluation.setup, "sim:ode");  // setup byte order
}

TEST(HandComputedTest, PreferRealDropsSimTwinsAndSetupFilterMatchesRefinements) {
  Library lib;
  lib.AddConfiguration("a", 10);
  lib.AddEvaluation("a", "sim:ode", {0, 0, 0, 0}, 6, {{"velocity_x", {100, 0}}});
  lib.AddEvaluation("a", "real", {0, 0, 0, 0}, 5, {{"velocity_x", {0, 0}}});
  QueryRequest q;
  q.state = {{State("slope_x"), 0, 1}};
  q.task = {{Perf("velocity_x"), 100.0, 1}};
  EXPECT_EQ(Query(lib, q).candidates[0].evaluation.setup, "real");
  q.prefer_real = false;
  // Same context: the tie goes to the larger n (the task plays no part in choosing e_max).
  EXPECT_EQ(Query(lib, q).candidates[0].evaluation.setup, "sim:ode");
  q.prefer_real = true;
  q.setups = {"sim"};  // admits sim:ode; the real twin is not admitted, so it does not count
  EXPECT_EQ(Query(lib, q).candidates[0].evaluation.setup, "sim:ode");
  q.setups = {"simulated"};
  Answer none = Query(lib, q);
  EXPECT_FALSE(none.choice);
  EXPECT_EQ(none.reason, "no evaluation matches the requested setups");
}

TEST(HandComputedTest, CriticismRejectsAndReportsAboveTheLastCandidate) {
  Library lib;
  lib.AddConfiguration("fast_low", 150);
  lib.AddConfiguration("steady", 50);
  lib.AddConfiguration("slow", 20);
  lib.AddEvaluation("fast_low", "sim", {0, 0, 0, 0}, 10, {{"velocity_x", {150, 0}}}, 4);
  lib.AddEvaluation("steady", "sim", {0, 0, 0, 0}, 10, {{"velocity_x", {100, 0}}}, 1);
  lib.AddEvaluation("slow", "sim", {0, 0, 0, 0}, 10, {{"velocity_x", {20, 0}}}, 9);
  QueryRequest q;
  q.state = {{State("slope_x"), 0, 1}};
  q.task = {{Perf("velocity_x"), 150.0, 1}};
  q.k = 1;
  Answer answer = Query(lib, q);
  ASSERT_TRUE(answer.choice);
  EXPECT_EQ(*answer.choice->configuration, "steady");
  ASSERT_EQ(answer.rejected.size(), 1u);  // slow ranks below the last candidate
  EXPECT_EQ(answer.rejected[0].configuration, "fast_low");
  EXPECT_EQ(answer.rejected[0].reason, "failure rate 0.40 > 0.20");
  EXPECT_EQ(answer.rejected[0].similarity, 1);

  q.max_failure_rate = 0.05;
  answer = Query(lib, q);
  EXPECT_FALSE(answer.choice);
  EXPECT_NE(answer.reason.find("rejected by criticism"), std::string::npos);
  EXPECT_EQ(answer.rejected.size(), 1u);  // the best k rejected
  q.criticize = false;
  EXPECT_EQ(*Query(lib, q).choice->configuration, "fast_low");
}

TEST(HandComputedTest, AverageBallparkWeighsParametersBySimilarity) {
  Library lib;
  lib.AddConfiguration("a", 100);
  lib.AddConfiguration("b", 50);
  lib.AddConfiguration("other_topology", 10, "topology_0");
  Behavior topology;
  topology.name = "topology_0";
  topology.kind = BehaviorKind::kGraph;
  lib.behaviors.push_back(topology);
  lib.AddEvaluation("a", "sim", {0, 0, 0, 0}, 5, {{"velocity_x", {0, 0}}});      // task 1
  lib.AddEvaluation("b", "sim", {0, 0, 0, 0}, 5, {{"velocity_x", {200, 0}}});    // task 0.75
  lib.AddEvaluation("other_topology", "sim", {0, 0, 0, 0}, 5, {{"velocity_x", {0, 0}}});
  QueryRequest q;
  q.state = {{State("slope_x"), 0, 1}};
  q.task = {{Perf("velocity_x"), 0.0, 1}};
  q.ballpark = BallparkMethod::kAverage;
  Answer answer = Query(lib, q);
  ASSERT_TRUE(answer.choice);
  EXPECT_FALSE(answer.choice->configuration);
  // Sim a = 1 (first by name among the two with Sim 1), b = 1 - 0.5^2 = 0.75.
  ASSERT_EQ(answer.choice->derived_from.size(), 2u);
  EXPECT_EQ(answer.choice->derived_from[0].first, "a");
  EXPECT_NEAR(answer.choice->derived_from[0].second, 1 / 1.75, 1e-12);
  EXPECT_NEAR(answer.choice->parameters.at("walking_speed.SpeedX"), (100 * 1 + 50 * 0.75) / 1.75,
              1e-12);
  EXPECT_EQ(answer.choice->parameters.at("posture.BodyHeight"), 0.25);
}

TEST(InvariantTest, AnEvaluationQueriedWithItsOwnContextAndMeansHasSimilarityOne) {
  RandomLibrary lib = MakeRandomLibrary(99, {});
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  int exact = 0;
  for (std::size_t i = 0; i < lib.evaluations.size(); i += 7) {
    const EvaluationRecord& e = lib.evaluations[i];
    QueryRequest q;
    for (std::size_t f = 0; f < lib.schema.state.size(); ++f) {
      q.state.push_back({f, e.context.Value(lib.schema, f), 1.0 + static_cast<double>(f)});
    }
    for (std::size_t j = 0; j < lib.schema.performance.size(); ++j) {
      q.task.push_back({j, e.stats.features[j].mean, 0.5});
    }
    q.setups = {e.setup};
    q.criticize = false;
    q.k = 1000;
    auto answer = query::Retrieve(**snapshot, q);
    ASSERT_TRUE(answer.ok());
    bool found = false;
    for (const Candidate& c : answer->candidates) {
      if (c.configuration != e.configuration) continue;
      found = true;
      EXPECT_NEAR(c.state_similarity, 1, 1e-12);
      if (c.evaluation.context == e.context.bins && c.evaluation.setup == e.setup) {
        EXPECT_NEAR(c.similarity, 1, 1e-12);
        ++exact;
      }
    }
    EXPECT_TRUE(found) << e.configuration;
  }
  EXPECT_GT(exact, 10);
}

TEST(InvariantTest, ZeroWeightIgnoresAFeature) {
  RandomLibrary lib = MakeRandomLibrary(5, {});
  auto snapshot = query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
  ASSERT_TRUE(snapshot.ok());
  for (std::uint64_t s = 0; s < 20; ++s) {
    QueryRequest q = MakeRandomQuery(s, lib.schema);
    if (q.state.empty() || q.task.empty()) continue;
    QueryRequest zero = q, removed = q;
    zero.state[0].weight = 0;
    zero.state[0].value += 0.37;  // a value without weight changes nothing
    zero.task[0].weight = 0;
    removed.state.erase(removed.state.begin());
    removed.task.erase(removed.task.begin());
    auto a = query::Retrieve(**snapshot, zero);
    auto b = query::Retrieve(**snapshot, removed);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->candidates.size(), b->candidates.size());
    for (std::size_t i = 0; i < a->candidates.size(); ++i) {
      EXPECT_EQ(a->candidates[i].configuration, b->candidates[i].configuration);
      EXPECT_EQ(a->candidates[i].similarity, b->candidates[i].similarity);
    }
  }
}

TEST(RequestCheckTest, RefusesBadRequestsNamingTheField) {
  auto snapshot = PaperLibrary().Snapshot();
  auto expect = [&](QueryRequest q, StatusCode code, const std::string& field) {
    auto answer = query::Retrieve(*snapshot, q);
    ASSERT_FALSE(answer.ok());
    EXPECT_EQ(answer.status().code(), code) << answer.status().ToString();
    EXPECT_EQ(answer.status().details().at("field"), field);
  };
  QueryRequest q = SpecQuery();
  q.state[0].value = std::nan("");
  expect(q, StatusCode::kInvalidArgument, "/state/step_hazard/value");
  q = SpecQuery();
  q.task[0].weight = -1;
  expect(q, StatusCode::kUnprocessable, "/task/velocity_x/weight");
  q = SpecQuery();
  q.task[0].value.reset();
  expect(q, StatusCode::kUnprocessable, "/task/velocity_x/value");
  q = SpecQuery();
  q.k = 0;
  expect(q, StatusCode::kUnprocessable, "/k");
  q = SpecQuery();
  q.state.push_back({99, 0, 1});
  expect(q, StatusCode::kInvalidArgument, "/state/4");
  q = SpecQuery();
  q.state.push_back(q.state[0]);
  expect(q, StatusCode::kUnprocessable, "/state/step_hazard");

  Library empty;
  Answer none = Query(empty, SpecQuery());
  EXPECT_FALSE(none.choice);
  EXPECT_EQ(none.reason, "the case base has no evaluations");
}

}  // namespace
}  // namespace bblib::testing
