// GraphEvaluator: every node and merge type against hand-computed values, the fixtures'
// oracles, recurrent edges, subgraphs and the error paths.
#include "graph/evaluator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "graph_builder.h"

namespace bblib {
namespace {

using testing_graph::GraphBuilder;
using testing_graph::LoadFixture;
constexpr double kPi = std::numbers::pi;

// out = TYPE(a, b, c): INPUT a, b, c (ids 1-3) feed ports 0.. of node 10, read by OUTPUT "out".
double Apply(const std::string& type, std::vector<double> args) {
  GraphBuilder builder;
  builder.Node(10, type, static_cast<int>(args.size())).Output(20, "out").Edge(10, 20);
  NamedValues inputs;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string name = std::string(1, static_cast<char>('a' + i));
    builder.Input(static_cast<std::int64_t>(i + 1), name)
        .Edge(static_cast<std::int64_t>(i + 1), 10, static_cast<int>(i));
    inputs[name] = args[i];
  }
  auto evaluator = GraphEvaluator::Create(builder.Build());
  EXPECT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  if (!evaluator.ok()) return std::nan("");
  auto outputs = evaluator->Step(inputs);
  EXPECT_TRUE(outputs.ok()) << outputs.status().ToString();
  return outputs.ok() ? outputs->at("out") : std::nan("");
}

TEST(GraphEvaluatorTest, UnaryNodeTypes) {
  EXPECT_EQ(Apply("PIPE", {2.5}), 2.5);
  EXPECT_EQ(Apply("DIVIDE", {4}), 0.25);
  EXPECT_EQ(Apply("DIVIDE", {0}), INFINITY);
  EXPECT_NEAR(Apply("SIN", {kPi / 6}), 0.5, 1e-15);
  EXPECT_NEAR(Apply("ASIN", {0.5}), kPi / 6, 1e-15);
  EXPECT_NEAR(Apply("COS", {kPi / 3}), 0.5, 1e-15);
  EXPECT_NEAR(Apply("TAN", {kPi / 4}), 1, 1e-15);
  EXPECT_NEAR(Apply("ACOS", {0.5}), kPi / 3, 1e-15);
  EXPECT_TRUE(std::isnan(Apply("ACOS", {2})));
  // tanh(0.5) = (e - 1) / (e + 1) with e = exp(1).
  EXPECT_NEAR(Apply("TANH", {0.5}), (std::exp(1.0) - 1) / (std::exp(1.0) + 1), 1e-15);
  EXPECT_EQ(Apply("ABS", {-3}), 3);
  EXPECT_EQ(Apply("SQRT", {2.25}), 1.5);
  EXPECT_TRUE(std::isnan(Apply("SQRT", {-1})));
  EXPECT_EQ(Apply("FSIGMOID", {0}), 0.5);
  // 1 / (1 + exp(-4.924273)) = 1 / 1.0072627... = 0.9927844...
  EXPECT_NEAR(Apply("FSIGMOID", {1}), 0.9927844, 1e-7);
  EXPECT_DOUBLE_EQ(Apply("FSIGMOID", {-0.5}), 1 / (1 + std::exp(4.924273 * 0.5)));
}

TEST(GraphEvaluatorTest, MultiPortNodeTypesTakeTheirPortsInOrder) {
  EXPECT_NEAR(Apply("ATAN2", {1, -1}), 3 * kPi / 4, 1e-15);  // atan2(y = port 0, x = port 1)
  EXPECT_NEAR(Apply("ATAN2", {-1, 0}), -kPi / 2, 1e-15);
  EXPECT_EQ(Apply("POW", {2, 10}), 1024);  // port 0 ^ port 1
  EXPECT_EQ(Apply("POW", {9, 0.5}), 3);
  EXPECT_TRUE(std::isnan(Apply("POW", {-8, 1.0 / 3})));
  EXPECT_EQ(Apply("MOD", {7.5, 2}), 1.5);  // fmod(port 0, port 1)
  EXPECT_EQ(Apply("MOD", {-7.5, 2}), -1.5);
  EXPECT_TRUE(std::isnan(Apply("MOD", {1, 0})));
  // Selectors: port 1 when port 0 satisfies the test, else port 2.
  EXPECT_EQ(Apply(">0", {1, 10, 20}), 10);
  EXPECT_EQ(Apply(">0", {0, 10, 20}), 20);
  EXPECT_EQ(Apply(">0", {-1, 10, 20}), 20);
  EXPECT_EQ(Apply("==0", {0, 10, 20}), 10);
  EXPECT_EQ(Apply("==0", {1e-10, 10, 20}), 10);
  EXPECT_EQ(Apply("==0", {0.1, 10, 20}), 20);
}

// A PIPE with one port of `merge` fed by a (w = 2), b (w = -1), c (w = 0.5) [and d (w = 1)].
double Merge(MergeType merge, double bias, double default_value, std::vector<double> values) {
  const double weights[] = {2, -1, 0.5, 1};
  GraphBuilder builder;
  builder.Node(10, "PIPE", 1, merge, bias, default_value).Output(20, "out").Edge(10, 20);
  NamedValues inputs;
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::string name = std::string(1, static_cast<char>('a' + i));
    builder.Input(static_cast<std::int64_t>(i + 1), name)
        .Edge(static_cast<std::int64_t>(i + 1), 10, 0, weights[i]);
    inputs[name] = values[i];
  }
  auto evaluator = GraphEvaluator::Create(builder.Build());
  EXPECT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  auto outputs = evaluator->Step(inputs);
  return outputs.ok() ? outputs->at("out") : std::nan("");
}

TEST(GraphEvaluatorTest, MergeTypesWithEdges) {
  // Weighted values: 2*3 = 6, -1*4 = -4, 0.5*-2 = -1 (and 1*10 = 10).
  const std::vector<double> three = {3, 4, -2};
  EXPECT_DOUBLE_EQ(Merge(MergeType::kSum, 0.5, 9, three), 0.5 + 6 - 4 - 1);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kWeightedSum, 0.5, 9, three), 1.0 / 3.5 + 0.5);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kProduct, 0.5, 9, three), 0.5 * 6 * -4 * -1);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMin, 0.5, 9, three), -4);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMax, 0.5, 9, three), 6);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMedian, 0.5, 9, three), -1 + 0.5);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMedian, 0.5, 9, {3, 4, -2, 10}), (-1 + 6) / 2.0 + 0.5);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMean, 0.5, 9, three), 1.0 / 3 + 0.5);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kNorm, 0.5, 9, three), std::sqrt(0.25 + 36 + 16 + 1));
  // The bias is a candidate of MIN and MAX (c_bagel): min(0, 6, 8) is 0.
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMin, 0, 9, {3, -8}), 0);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMax, 100, 9, three), 100);
}

TEST(GraphEvaluatorTest, MergeTypesWithoutEdgesUseTheDefault) {
  EXPECT_DOUBLE_EQ(Merge(MergeType::kSum, 0.5, 3, {}), 3.5);           // b + d
  EXPECT_DOUBLE_EQ(Merge(MergeType::kWeightedSum, 0.5, 3, {}), 3.5);   // d / 1 + b
  EXPECT_DOUBLE_EQ(Merge(MergeType::kProduct, 0.5, 3, {}), 1.5);       // b * d
  EXPECT_DOUBLE_EQ(Merge(MergeType::kProduct, 0, 3, {}), 0);
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMin, 0.5, 3, {}), 0.5);           // min(b, d)
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMax, 0.5, 3, {}), 3);             // max(b, d)
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMedian, 0.5, 3, {}), 3.5);        // d + b
  EXPECT_DOUBLE_EQ(Merge(MergeType::kMean, 0.5, 3, {}), 3.5);          // d + b
  EXPECT_DOUBLE_EQ(Merge(MergeType::kNorm, 3, 4, {}), 5);              // sqrt(b^2 + d^2)
}

TEST(GraphEvaluatorTest, WeightedSumWithZeroWeightsIsTheBias) {
  GraphBuilder builder;
  builder.Input(1, "a").Node(10, "PIPE", 1, MergeType::kWeightedSum, 0.25).Output(20, "out");
  builder.Edge(1, 10, 0, 0).Edge(10, 20);
  auto evaluator = GraphEvaluator::Create(builder.Build());
  ASSERT_TRUE(evaluator.ok());
  EXPECT_EQ(evaluator->Step({{"a", 7}})->at("out"), 0.25);
}

TEST(GraphEvaluatorTest, SimpleTestIsTheSumOfSquares) {
  auto evaluator = GraphEvaluator::Create(LoadFixture("simpleTest.yml"));
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->InputNames(), (std::vector<std::string>{"INPUT2", "INPUT4"}));
  EXPECT_EQ(evaluator->OutputNames(), (std::vector<std::string>{"OUTPUT14"}));
  EXPECT_EQ(evaluator->Step({{"INPUT2", 3}, {"INPUT4", 5}})->at("OUTPUT14"), 34);
  for (double x : {-2.0, 0.0, 1.5}) {
    for (double y : {-1.0, 4.0}) {
      EXPECT_DOUBLE_EQ(evaluator->Step({{"INPUT2", x}, {"INPUT4", y}})->at("OUTPUT14"),
                       x * x + y * y);
    }
  }
}

TEST(GraphEvaluatorTest, GuiTestGraphPassesItsInputsThroughOneByAbs) {
  auto evaluator = GraphEvaluator::Create(LoadFixture("gui_test_graph.yml"));
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  auto out = evaluator->Step({{"INPUT1", 1.5}, {"INPUT2", -2}, {"INPUT3", -3.25}, {"INPUT4", 4}});
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->at("OUTPUT1"), 1.5);
  EXPECT_EQ(out->at("OUTPUT2"), -2);    // through PIPE1
  EXPECT_EQ(out->at("OUTPUT3"), 3.25);  // through ABS1
  EXPECT_EQ(out->at("OUTPUT4"), 4);
}

TEST(GraphEvaluatorTest, AcosTestIsAcos) {
  auto evaluator = GraphEvaluator::Create(LoadFixture("acosTest.yml"));
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  for (double x : {-1.0, -0.5, 0.0, 0.3, 1.0}) {
    EXPECT_DOUBLE_EQ(evaluator->Step({{"INPUT1", x}})->at("OUTPUT3"), std::acos(x));
  }
  EXPECT_TRUE(std::isnan(evaluator->Step({{"INPUT1", 1.5}})->at("OUTPUT3")));
}

TEST(GraphEvaluatorTest, InputValueIsThePortDefaultAndUnsetInputsUseTheirDefault) {
  // An INPUT node with a SUM port of bias 1 and default 4: value + 1, or 4 + 1 when unset.
  GraphBuilder builder;
  builder.Node(1, "INPUT", 1, MergeType::kSum, 1, 4).Output(2, "out").Edge(1, 2);
  auto evaluator = GraphEvaluator::Create(builder.Build());
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->Step({{"INPUT1", 2}})->at("out"), 3);
  EXPECT_EQ(evaluator->Step({})->at("out"), 5);
}

TEST(GraphEvaluatorTest, RecurrentEdgeCarriesThePreviousStep) {
  // acc = u + acc(previous): a running sum.
  GraphBuilder sum;
  sum.Input(1, "u").Node(2, "PIPE").Output(3, "out").Edge(1, 2).Edge(2, 2, 0, 1, true).Edge(2, 3);
  auto evaluator = GraphEvaluator::Create(sum.Build());
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->Step({{"u", 1}})->at("out"), 1);
  EXPECT_EQ(evaluator->Step({{"u", 2}})->at("out"), 3);
  EXPECT_EQ(evaluator->Step({{"u", 4}})->at("out"), 7);
  evaluator->Reset();
  EXPECT_EQ(evaluator->Step({{"u", 1}})->at("out"), 1);
}

TEST(GraphEvaluatorTest, RecurrentEdgeFromAnEarlierNodeIsADelay) {
  // B (id 3) reads A (id 2) over a recurrent edge; A runs first, yet B sees A's previous value.
  GraphBuilder delay;
  delay.Input(1, "x").Node(2, "PIPE").Node(3, "PIPE").Output(4, "out");
  delay.Edge(1, 2).Edge(2, 3, 0, 1, true).Edge(3, 4);
  auto evaluator = GraphEvaluator::Create(delay.Build());
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->Step({{"x", 5}})->at("out"), 0);
  EXPECT_EQ(evaluator->Step({{"x", 6}})->at("out"), 5);
  EXPECT_EQ(evaluator->Step({{"x", 7}})->at("out"), 6);
  EXPECT_EQ(evaluator->NodeValue(2), 7);
}

TEST(GraphEvaluatorTest, RecurrentEdgeFromALaterNode) {
  // A (id 2) = x + B(previous), B (id 3) = 2 A: 1, 3, 7 for x = 1.
  GraphBuilder loop;
  loop.Input(1, "x").Node(2, "PIPE").Node(3, "PIPE").Output(4, "out");
  loop.Edge(1, 2).Edge(3, 2, 0, 1, true).Edge(2, 3, 0, 2).Edge(2, 4);
  auto evaluator = GraphEvaluator::Create(loop.Build());
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->Step({{"x", 1}})->at("out"), 1);
  EXPECT_EQ(evaluator->Step({{"x", 1}})->at("out"), 3);
  EXPECT_EQ(evaluator->Step({{"x", 1}})->at("out"), 7);
}

TEST(GraphEvaluatorTest, SubgraphRunsByPortName) {
  // square: INPUT x -> PIPE (PRODUCT, bias 1, x twice) -> OUTPUT y.
  GraphBuilder square;
  square.Input(1, "x").Node(2, "PIPE", 1, MergeType::kProduct, 1).Output(3, "y");
  square.Edge(1, 2).Edge(1, 2).Edge(2, 3);
  Graph square_graph = square.Build();
  GraphBuilder top;
  top.Input(1, "a").Output(3, "out").Edge(1, 2).Edge(2, 3, 0, 0.5);
  top.Node(2, "SUBGRAPH", 1);
  top.Last().inputs[0].name = "x";
  top.Last().outputs = {"y"};
  top.Last().subgraph = "square";
  GraphLookup lookup = [&](const std::string& name) -> Result<Graph> {
    if (name == "square") return square_graph;
    return NotFound("no graph " + name);
  };
  auto evaluator = GraphEvaluator::Create(top.Build(), lookup);
  ASSERT_TRUE(evaluator.ok()) << evaluator.status().ToString();
  EXPECT_EQ(evaluator->Step({{"a", 3}})->at("out"), 4.5);
  // Without a lookup, or with a port the subgraph lacks, or a graph containing itself: errors.
  EXPECT_EQ(GraphEvaluator::Create(top.Build()).status().code(), StatusCode::kFailedPrecondition);
  top.Last().inputs[0].name = "z";
  EXPECT_EQ(GraphEvaluator::Create(top.Build(), lookup).status().code(),
            StatusCode::kUnprocessable);
  top.Last().inputs[0].name = "x";
  top.Last().subgraph = "self";
  Graph self = top.Build();
  GraphLookup loops = [&](const std::string&) -> Result<Graph> { return self; };
  EXPECT_EQ(GraphEvaluator::Create(self, loops).status().code(), StatusCode::kUnprocessable);
}

TEST(GraphEvaluatorTest, Errors) {
  GraphBuilder wrong_arity;
  wrong_arity.Input(1, "a").Node(2, "ATAN2", 1).Output(3, "out").Edge(1, 2).Edge(2, 3);
  Status arity = GraphEvaluator::Create(wrong_arity.Build()).status();
  EXPECT_EQ(arity.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(arity.details().at("field"), "/nodes/1/inputs");
  auto evaluator = GraphEvaluator::Create(LoadFixture("acosTest.yml"));
  ASSERT_TRUE(evaluator.ok());
  EXPECT_EQ(evaluator->Step({{"nope", 1}}).status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(evaluator->Step({{"OUTPUT3", 1}}).status().code(), StatusCode::kUnprocessable);
  EXPECT_EQ(evaluator->Step({{"INPUT1", NAN}}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bblib
