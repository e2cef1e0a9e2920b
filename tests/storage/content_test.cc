// Behaviors and configurations: round trips through the file (the canonical-JSON reader),
// aliases, kinds, listing and filtering evaluations.
#include <gtest/gtest.h>

#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib::testing {
namespace {

class ContentTest : public StoreTest {};

Behavior GraphBehavior() {
  Behavior b;
  b.name = "topology_0";
  b.kind = BehaviorKind::kGraph;
  GraphNode in{1, "speed \"in\"", "INPUT", {}, {"out1"}, ""};
  GraphNode pipe{2, "pipe2", "PIPE", {{"in1", 0.5, -1.25, MergeType::kWeightedSum}}, {"out1"}, ""};
  GraphNode out{3, "out3", "OUTPUT", {{"in1", 0, 0, MergeType::kSum}, {"in2", 0, 0, MergeType::kMax}},
                {}, ""};
  b.graph.nodes = {out, in, pipe};  // not in id order: the store canonicalizes
  b.graph.edges = {{2, 0, 3, 0, 1.5, false}, {1, 0, 2, 0, 0.1, false}, {1, 0, 2, 0, 0.1, false},
                   {3, 0, 2, 0, 1, true}};
  b.graph.edges[3] = {2, 0, 3, 1, -2, false};
  return b;
}

TEST_P(ContentTest, BehaviorsAndConfigurationsSurviveReopening) {
  std::string path = Location("lib.db");
  Behavior graph = GraphBehavior();
  Behavior nested = ParameterBehavior("planar_pattern", 50);
  nested.parameters["walking_speed.LengthFactor"] = 0.51;
  nested.parameters["walking_speed_x"] = 1e-7;
  nested.aliases = {"pattern"};
  ConfigurationSpec spec;
  spec.name = "planar_rigid_test3";
  spec.topology = "topology_0";
  spec.behaviors = {{"pattern", 1}, {"b1", 0.25}};
  spec.merge_type = "weighted";
  {
    auto store = MustOpen(path);
    Populate(*store);
    auto put = store->PutBehavior("hexapod", graph, NamePolicy::kConflict);
    ASSERT_TRUE(put.ok()) << put.status().ToString();
    EXPECT_TRUE(put->created);
    ASSERT_TRUE(store->PutBehavior("hexapod", nested, NamePolicy::kConflict).ok());
    auto config = store->PutConfiguration("hexapod", spec, NamePolicy::kConflict);
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    // The same content again is idempotent.
    auto again = store->PutBehavior("hexapod", graph, NamePolicy::kConflict);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->created);
    EXPECT_EQ(again->hash, put->hash);
  }
  auto store = MustOpen(path);
  auto read_graph = store->GetBehavior("hexapod", "topology_0");
  ASSERT_TRUE(read_graph.ok()) << read_graph.status().ToString();
  Behavior expected = graph;
  expected.graph.Canonicalize();
  EXPECT_EQ(read_graph->graph, expected.graph);
  EXPECT_EQ(read_graph->Hash(), expected.Hash());
  auto read_nested = store->GetBehavior("hexapod", "pattern");  // by alias
  ASSERT_TRUE(read_nested.ok());
  EXPECT_EQ(read_nested->name, "planar_pattern");
  EXPECT_EQ(read_nested->parameters, nested.parameters);
  auto read_spec = store->GetConfiguration("hexapod", "planar_rigid_test3");
  ASSERT_TRUE(read_spec.ok());
  EXPECT_EQ(read_spec->topology, "topology_0");
  EXPECT_EQ(read_spec->merge_type, "weighted");
  std::vector<std::pair<std::string, double>> members = {{"planar_pattern", 1}, {"b1", 0.25}};
  EXPECT_EQ(read_spec->behaviors, members);
  auto list = store->ListBehaviors("hexapod");
  ASSERT_TRUE(list.ok());
  std::vector<std::string> names;
  for (const auto& b : *list) names.push_back(b.name);
  EXPECT_EQ(names, (std::vector<std::string>{"b1", "b2", "b3", "planar_pattern", "topology_0"}));
}

TEST_P(ContentTest, ConfigurationsNeedKnownBehaviorsOfTheRightKind) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  ASSERT_TRUE(store->PutBehavior("hexapod", GraphBehavior(), NamePolicy::kConflict).ok());
  std::string before = Dump(*store);
  struct Case {
    ConfigurationSpec spec;
    StatusCode code;
    std::string message, field;
  };
  ConfigurationSpec unknown = Config("cu", "ghost");
  ConfigurationSpec graph_member = Config("cg", "topology_0");
  ConfigurationSpec parameter_topology = Config("ct", "b1");
  parameter_topology.topology = "b2";
  ConfigurationSpec clash = Config("c1", "b2");
  std::vector<Case> cases = {
      {unknown, StatusCode::kUnprocessable, "configuration 'cu' names unknown behavior 'ghost'",
       "/behaviors/ghost"},
      {graph_member, StatusCode::kUnprocessable,
       "behavior 'topology_0' of a configuration must be a parameter behavior",
       "/behaviors/topology_0"},
      {parameter_topology, StatusCode::kUnprocessable,
       "topology 'b2' is not a graph behavior", "/topology"},
  };
  for (const Case& c : cases) {
    auto result = store->PutConfiguration("hexapod", c.spec, NamePolicy::kConflict);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), c.code);
    EXPECT_EQ(result.status().message(), c.message);
    EXPECT_EQ(result.status().details().at("field"), c.field);
    EXPECT_EQ(Dump(*store), before);
  }
  auto conflict = store->PutConfiguration("hexapod", clash, NamePolicy::kConflict);
  EXPECT_EQ(conflict.status().code(), StatusCode::kConflict);
  EXPECT_EQ(conflict.status().message(), "configuration 'c1' already exists with other content");
  EXPECT_EQ(Dump(*store), before);
  auto missing = store->GetConfiguration("hexapod", "c404");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), "configuration 'c404' does not exist in case base 'hexapod'");
  EXPECT_EQ(store->CreateCaseBase(ReferenceHexapodSchema()).code(), StatusCode::kConflict);
}

TEST_P(ContentTest, EvaluationsFilterBySetupConfigurationAndPage) {
  auto store = MustOpen(Location("lib.db"));
  Populate(*store);
  auto experiences = RandomExperiences(12, 60, "e", "op1");
  experiences[0].setup = "sim:ode-v1";
  ASSERT_TRUE(store->RecordExperiences("hexapod", experiences).ok());
  auto all = store->ListEvaluations("hexapod", {});
  ASSERT_TRUE(all.ok());
  EvaluationFilter sim;
  sim.setup = "sim";
  auto sims = store->ListEvaluations("hexapod", sim);
  ASSERT_TRUE(sims.ok());
  std::size_t expected = 0;
  bool refined = false;
  for (const auto& r : *all) {
    expected += SetupMatches("sim", r.setup);
    refined = refined || r.setup == "sim:ode-v1";
  }
  EXPECT_TRUE(refined);
  EXPECT_EQ(sims->size(), expected);
  EvaluationFilter c2;
  c2.configuration = "c2";
  c2.offset = 1;
  c2.limit = 2;
  auto page = store->ListEvaluations("hexapod", c2);
  ASSERT_TRUE(page.ok());
  std::vector<EvaluationRecord> c2_all;
  for (const auto& r : *all) {
    if (r.configuration == "c2") c2_all.push_back(r);
  }
  ASSERT_GE(c2_all.size(), 3u);
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].context, c2_all[1].context);
  EXPECT_EQ((*page)[1].setup, c2_all[2].setup);
  c2.configuration = "c404";
  EXPECT_EQ(store->ListEvaluations("hexapod", c2).status().code(), StatusCode::kUnprocessable);
}

BBLIB_STORE_TEST_SUITE(ContentTest);

}  // namespace
}  // namespace bblib::testing
