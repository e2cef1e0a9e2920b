// ParseBagelGraph / EmitBagelGraph on the shipped Bagel fixtures (both dialects), the round
// trip, and every error path with its file, line and field.
#include "protocol/bagel_yaml.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace bblib {
namespace {

std::string ReadFixture(const std::string& name) {
  std::ifstream in(std::string(BBLIB_TEST_DATA_DIR) + "/bagel/" + name);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_FALSE(text.str().empty()) << name;
  return text.str();
}

Graph ParseFixture(const std::string& name) {
  Result<Graph> graph = ParseBagelGraph(ReadFixture(name), name);
  EXPECT_TRUE(graph.ok()) << name << ": " << graph.status().ToString();
  return graph.ok() ? graph.value() : Graph{};
}

const GraphNode& Node(const Graph& graph, std::int64_t id) {
  const GraphNode* node = graph.FindNode(id);
  EXPECT_NE(node, nullptr) << id;
  static const GraphNode kNone;
  return node != nullptr ? *node : kNone;
}

// Expects an error with this code, field and line, naming `label` as the file.
void ExpectError(const std::string& text, StatusCode code, const std::string& field, int line) {
  Result<Graph> graph = ParseBagelGraph(text, "bad.yml");
  ASSERT_FALSE(graph.ok()) << text;
  const Status& status = graph.status();
  EXPECT_EQ(status.code(), code) << status.ToString();
  EXPECT_EQ(status.details().count("file"), 1u) << status.ToString();
  if (status.details().count("file") == 1) {
    EXPECT_EQ(status.details().at("file"), "bad.yml");
  }
  if (!field.empty()) {
    ASSERT_EQ(status.details().count("field"), 1u) << status.ToString();
    EXPECT_EQ(status.details().at("field"), field);
  }
  if (line > 0) {
    ASSERT_EQ(status.details().count("line"), 1u) << status.ToString();
    EXPECT_EQ(status.details().at("line"), std::to_string(line)) << status.ToString();
  }
}

TEST(BagelYamlTest, SimpleTestIndexKeyedKeepsRepeatedEdges) {
  Graph graph = ParseFixture("simpleTest.yml");
  ASSERT_EQ(graph.nodes.size(), 5u);
  ASSERT_EQ(graph.edges.size(), 6u);
  // Sorted by id, default names <TYPE><id>, default port names.
  EXPECT_EQ(graph.nodes[0].id, 2);
  EXPECT_EQ(graph.nodes[0].name, "INPUT2");
  EXPECT_EQ(graph.nodes[0].type, "INPUT");
  ASSERT_EQ(graph.nodes[0].outputs.size(), 1u);
  EXPECT_EQ(graph.nodes[0].outputs[0], "out1");
  const GraphNode& pipe = Node(graph, 8);
  EXPECT_EQ(pipe.name, "PIPE8");
  ASSERT_EQ(pipe.inputs.size(), 1u);
  EXPECT_EQ(pipe.inputs[0].name, "in1");
  EXPECT_EQ(pipe.inputs[0].merge, MergeType::kProduct);
  EXPECT_EQ(pipe.inputs[0].bias, 1);
  EXPECT_TRUE(Node(graph, 14).outputs.empty());
  EXPECT_EQ(Node(graph, 14).inputs[0].merge, MergeType::kSum);
  // The edge 2 -> 8 is listed twice and kept twice (x * x).
  int repeated = 0;
  for (const auto& edge : graph.edges) {
    if (edge.from_node == 2 && edge.to_node == 8) ++repeated;
    EXPECT_EQ(edge.weight, 1);
    EXPECT_FALSE(edge.ignore_for_sort);
  }
  EXPECT_EQ(repeated, 2);
}

TEST(BagelYamlTest, GuiTestGraphNameKeyedDropsLayout) {
  Graph graph = ParseFixture("gui_test_graph.yml");
  ASSERT_EQ(graph.nodes.size(), 10u);
  ASSERT_EQ(graph.edges.size(), 6u);
  EXPECT_EQ(Node(graph, 1).name, "INPUT1");
  EXPECT_TRUE(Node(graph, 1).inputs.empty());
  EXPECT_EQ(Node(graph, 10).type, "ABS");
  EXPECT_EQ(Node(graph, 10).name, "ABS1");
  EXPECT_EQ(Node(graph, 5).inputs.size(), 1u);
  EXPECT_TRUE(Node(graph, 5).outputs.empty());
  // INPUT3 -> ABS1 -> OUTPUT3.
  GraphEdge into_abs{3, 0, 10, 0, 1, false};
  GraphEdge out_of_abs{10, 0, 7, 0, 1, false};
  EXPECT_EQ(std::count(graph.edges.begin(), graph.edges.end(), into_abs), 1);
  EXPECT_EQ(std::count(graph.edges.begin(), graph.edges.end(), out_of_abs), 1);
  EXPECT_EQ(graph.CanonicalJson().find("pos"), std::string::npos);
}

TEST(BagelYamlTest, NanAndAcosFixtures) {
  Graph acos = ParseFixture("acosTest.yml");
  EXPECT_EQ(acos.nodes.size(), 3u);
  EXPECT_EQ(acos.edges.size(), 2u);
  EXPECT_EQ(Node(acos, 2).type, "ACOS");
  Graph nan = ParseFixture("nanTest.yml");
  EXPECT_EQ(nan.nodes.size(), 4u);
  EXPECT_EQ(nan.edges.size(), 4u);
  EXPECT_EQ(Node(nan, 4).inputs[0].merge, MergeType::kProduct);
  EXPECT_EQ(Node(nan, 2).inputs[0].bias, -1.5);
  EXPECT_EQ(Node(nan, 3).inputs[0].bias, 0.5);
  Graph nan2 = ParseFixture("nan2Test.yml");
  EXPECT_EQ(nan2.nodes.size(), 5u);
  EXPECT_EQ(nan2.edges.size(), 4u);
  EXPECT_EQ(Node(nan2, 4).inputs[0].bias, -0.5);
}

TEST(BagelYamlTest, BothDialectsGiveTheSameCanonicalGraph) {
  // acosTest.yml written by name, with its defaults spelled out and the nodes in another order.
  const std::string by_name = R"(model: bagel
nodes:
  - {name: INPUT1, type: INPUT, id: 1, inputs: [{name: in1, bias: 0, default: 0, type: SUM}],
     outputs: [{name: out1}]}
  - {name: OUTPUT3, type: OUTPUT, id: 3, inputs: [{name: in1, idx: 0, type: SUM}]}
  - {name: ACOS2, type: acos, id: 2, inputs: [{name: in1, bias: 0, default: 0, type: sum}],
     outputs: [{name: out1}], pos: {x: 1, y: 2}}
edges:
  - {fromNode: ACOS2, fromNodeOutput: out1, toNode: OUTPUT3, toNodeInput: in1, weight: 1,
     ignore_for_sort: 0, vertices: []}
  - {fromNode: INPUT1, fromNodeOutput: out1, toNode: ACOS2, toNodeInput: in1, weight: 1}
)";
  Result<Graph> named = ParseBagelGraph(by_name, "named.yml");
  ASSERT_TRUE(named.ok()) << named.status().ToString();
  Graph indexed = ParseFixture("acosTest.yml");
  EXPECT_EQ(named.value(), indexed);
  EXPECT_EQ(named->CanonicalJson(), indexed.CanonicalJson());
}

TEST(BagelYamlTest, EmitParsesBackToAnEqualGraph) {
  for (const char* name : {"simpleTest.yml", "gui_test_graph.yml", "acosTest.yml", "nanTest.yml",
                           "nan2Test.yml"}) {
    Graph graph = ParseFixture(name);
    std::string text = EmitBagelGraph(graph);
    EXPECT_TRUE(LooksLikeBagelGraph(text)) << text;
    Result<Graph> back = ParseBagelGraph(text, "emitted.yml");
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().ToString() << "\n" << text;
    EXPECT_EQ(back.value(), graph) << name << "\n" << text;
  }
}

TEST(BagelYamlTest, EmitRoundTripsAwkwardNamesNumbersAndRecurrentEdges) {
  Graph graph;
  graph.nodes.push_back({1, "true", "INPUT", {}, {"~"}, ""});
  graph.nodes.push_back({2, "sel: >0", ">0",
                         {{"cond", 0.1, -2.5e-7, MergeType::kWeightedSum},
                          {"then", 1e300, 0, MergeType::kMedian},
                          {"else", -0.0, 3, MergeType::kNorm}},
                         {"out1", "out 2"}, ""});
  graph.nodes.push_back({3, "123", "OUTPUT", {{"null", 0, 0, MergeType::kMax}}, {}, ""});
  graph.nodes.push_back({4, "sub", "SUBGRAPH", {}, {"y"}, "library graph: square"});
  graph.edges.push_back({1, 0, 2, 0, 0.1, false});
  graph.edges.push_back({1, 0, 2, 0, 0.1, false});
  graph.edges.push_back({2, 1, 2, 2, -1.0 / 3.0, true});
  graph.edges.push_back({2, 0, 3, 0, 2, false});
  graph.Canonicalize();
  ASSERT_TRUE(graph.Validate().ok()) << graph.Validate().ToString();
  std::string text = EmitBagelGraph(graph);
  Result<Graph> back = ParseBagelGraph(text, "emitted.yml");
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << text;
  EXPECT_EQ(back.value(), graph) << text;
}

TEST(BagelYamlTest, AcceptsJsonText) {
  const std::string json = R"({"nodes": [{"id": 1, "type": "INPUT"},
    {"id": 2, "type": "OUTPUT", "inputs": [{"idx": 0, "bias": 0, "default": 0, "type": "SUM"}]}],
    "edges": [{"fromNodeId": 1, "fromNodeOutputIdx": 0, "toNodeId": 2, "toNodeInputIdx": 0,
               "weight": 2.5}]})";
  Result<Graph> graph = ParseBagelGraph(json, "g.json");
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(graph->edges[0].weight, 2.5);
  EXPECT_TRUE(LooksLikeBagelGraph(json));
  EXPECT_FALSE(LooksLikeBagelGraph("name: walk\nparameters: {a: 1}\n"));
  EXPECT_FALSE(LooksLikeBagelGraph("[unclosed"));
}

// Lines below are 1-based: the first line of each text is line 1.
TEST(BagelYamlTest, UnknownNodeTypeNamesFileLineAndField) {
  ExpectError("nodes:\n  - id: 1\n    type: INPUT\n  - id: 2\n    type: FROBNICATE\nedges: []\n",
              StatusCode::kUnprocessable, "/nodes/1/type", 5);
}

TEST(BagelYamlTest, UnknownMergeTypeIsAnError) {
  ExpectError(
      "nodes:\n  - id: 1\n    type: OUTPUT\n    inputs:\n      - {idx: 0, type: AVERAGE}\n"
      "edges: []\n",
      StatusCode::kUnprocessable, "/nodes/0/inputs/0/type", 5);
}

TEST(BagelYamlTest, DanglingEdgesAreErrors) {
  const std::string nodes =
      "nodes:\n  - {id: 1, type: INPUT}\n  - {id: 2, type: OUTPUT, inputs: [{idx: 0}]}\n";
  ExpectError(nodes + "edges:\n  - {fromNodeId: 1, fromNodeOutputIdx: 0, toNodeId: 7, "
                      "toNodeInputIdx: 0, weight: 1}\n",
              StatusCode::kUnprocessable, "/edges/0/toNodeId", 5);
  ExpectError(nodes + "edges:\n  - {fromNodeId: 1, fromNodeOutputIdx: 1, toNodeId: 2, "
                      "toNodeInputIdx: 0, weight: 1}\n",
              StatusCode::kUnprocessable, "/edges/0/fromNodeOutputIdx", 5);
  ExpectError(nodes + "edges:\n  - {fromNode: INPUT1, fromNodeOutput: out1, toNode: NOPE, "
                      "toNodeInput: in1}\n",
              StatusCode::kUnprocessable, "/edges/0/toNode", 5);
  ExpectError(nodes + "edges:\n  - {fromNode: INPUT1, fromNodeOutput: out9, toNode: OUTPUT2, "
                      "toNodeInput: in1}\n",
              StatusCode::kUnprocessable, "/edges/0/fromNodeOutput", 5);
}

TEST(BagelYamlTest, WrongTypesAreErrors) {
  ExpectError("nodes:\n  - id: 1\n    type: OUTPUT\n    inputs:\n      - {idx: 0, bias: fast}\n",
              StatusCode::kInvalidArgument, "/nodes/0/inputs/0/bias", 5);
  // A quoted number is a string.
  ExpectError("nodes:\n  - id: 1\n    type: OUTPUT\n    inputs:\n      - {idx: 0, bias: '1'}\n",
              StatusCode::kInvalidArgument, "/nodes/0/inputs/0/bias", 5);
  ExpectError("nodes:\n  - id: one\n    type: INPUT\n", StatusCode::kInvalidArgument,
              "/nodes/0/id", 2);
  ExpectError("nodes:\n  - id: 1\n    type: [INPUT]\n", StatusCode::kInvalidArgument,
              "/nodes/0/type", 3);
  ExpectError("nodes:\n  - {id: 1, type: INPUT}\n  - {id: 2, type: OUTPUT, inputs: [{}]}\n"
              "edges:\n  - {fromNodeId: 1, fromNodeOutputIdx: 0, toNodeId: 2, toNodeInputIdx: 0,"
              " weight: .nan}\n",
              StatusCode::kInvalidArgument, "/edges/0/weight", 5);
  ExpectError("nodes:\n  - {id: 1, type: INPUT}\n  - {id: 2, type: OUTPUT, inputs: [{}]}\n"
              "edges:\n  - {fromNodeId: 1, fromNodeOutputIdx: 0, toNodeId: 2, toNodeInputIdx: 0,"
              " ignore_for_sort: 7}\n",
              StatusCode::kInvalidArgument, "/edges/0/ignore_for_sort", 5);
  ExpectError("nodes: {id: 1}\nedges: []\n", StatusCode::kInvalidArgument, "/nodes", 1);
  ExpectError("model: other\nnodes: []\n", StatusCode::kUnprocessable, "/model", 1);
  ExpectError("nodes:\n  - {id: 1}\n", StatusCode::kInvalidArgument, "/nodes/0/type", 2);
  ExpectError("", StatusCode::kInvalidArgument, "", 0);
  ExpectError("- 1\n- 2\n", StatusCode::kInvalidArgument, "", 1);
}

TEST(BagelYamlTest, StructuralErrors) {
  ExpectError("nodes:\n  - {id: 1, type: INPUT}\n  - {id: 1, type: PIPE, inputs: [{}]}\n",
              StatusCode::kUnprocessable, "/nodes/1/id", 3);
  ExpectError("nodes:\n  - {id: 1, type: INPUT, name: a}\n  - {id: 2, type: INPUT, name: a}\n",
              StatusCode::kUnprocessable, "/nodes/1/name", 3);
  ExpectError("nodes:\n  - id: 1\n    type: PIPE\n    inputs: [{idx: 0}, {idx: 0}]\n",
              StatusCode::kUnprocessable, "/nodes/0/inputs/1/idx", 4);
  // A PIPE without an input port fails Graph::Validate; the file is still named.
  ExpectError("nodes:\n  - {id: 1, type: PIPE}\n", StatusCode::kUnprocessable, "/nodes/0/inputs",
              0);
}

TEST(BagelYamlTest, CyclesNeedAnIgnoreForSortEdge) {
  const std::string nodes =
      "nodes:\n  - {id: 1, type: PIPE, inputs: [{idx: 0}]}\n"
      "  - {id: 2, type: PIPE, inputs: [{idx: 0}]}\n";
  const std::string forward =
      "  - {fromNodeId: 1, fromNodeOutputIdx: 0, toNodeId: 2, toNodeInputIdx: 0, weight: 1}\n";
  ExpectError(nodes + "edges:\n" + forward +
                  "  - {fromNodeId: 2, fromNodeOutputIdx: 0, toNodeId: 1, toNodeInputIdx: 0}\n",
              StatusCode::kUnprocessable, "/edges", 0);
  Result<Graph> ok = ParseBagelGraph(
      nodes + "edges:\n" + forward +
          "  - {fromNodeId: 2, fromNodeOutputIdx: 0, toNodeId: 1, toNodeInputIdx: 0,"
          " ignore_for_sort: true}\n",
      "loop.yml");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(std::count_if(ok->edges.begin(), ok->edges.end(),
                          [](const GraphEdge& e) { return e.ignore_for_sort; }),
            1);
}

TEST(BagelYamlTest, MalformedYamlNamesTheLine) {
  ExpectError("nodes:\n  - {id: 1, type: INPUT\nedges: []\n", StatusCode::kInvalidArgument, "",
              3);
  ExpectError("nodes:\n  - id: 1\n   bad indentation: [\n", StatusCode::kInvalidArgument, "", 0);
}

}  // namespace
}  // namespace bblib
