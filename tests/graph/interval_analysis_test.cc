// Interval analysis: the nan fixtures on ranges with and without their poles, graphs with known
// singular points, recurrent fixed points, and soundness against the evaluator on random points.
#include "graph/interval_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "graph/evaluator.h"
#include "graph_builder.h"

namespace bblib {
namespace {

using testing_graph::GraphBuilder;
using testing_graph::LoadFixture;
constexpr double kPi = std::numbers::pi;

GraphCheckReport Check(const Graph& graph, const std::map<std::string, Interval>& ranges) {
  auto report = CheckGraph(graph, ranges);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return report.ok() ? report.value() : GraphCheckReport{};
}

bool Flags(const GraphCheckReport& report, const std::string& node, SingularityKind kind) {
  for (const auto& s : report.singularities) {
    if (s.node == node && s.kind == kind) return true;
  }
  return false;
}

Interval Output(const GraphCheckReport& report, const std::string& name) {
  for (const auto& [output, range] : report.outputs) {
    if (output == name) return range;
  }
  ADD_FAILURE() << "no output " << name;
  return {};
}

TEST(IntervalAnalysisTest, NanTestIsFlaggedOnlyAroundItsPoles) {
  // OUTPUT = 1/(x - 1.5) * 1/(x + 0.5): poles at 1.5 (DIVIDE2) and -0.5 (DIVIDE3).
  Graph graph = LoadFixture("nanTest.yml");
  GraphCheckReport clean = Check(graph, {{"INPUT1", Interval::Of(0, 1)}});
  EXPECT_TRUE(clean.ok()) << RenderGraphCheck(clean);
  // The OUTPUT is a PRODUCT with bias 0: 0 * a * b is 0 away from the poles, NaN (0 * inf) at
  // them. On [0, 1]: 1/(x - 1.5) in [-2, -2/3], 1/(x + 0.5) in [2/3, 2].
  EXPECT_EQ(Output(clean, "OUTPUT4"), Interval::Point(0));
  for (const auto& node : clean.nodes) {
    if (node.node == "DIVIDE2") {
      EXPECT_EQ(node.range.lo, -2);
      EXPECT_NEAR(node.range.hi, -2.0 / 3, 1e-15);
      EXPECT_GE(node.range.hi, -2.0 / 3);
    }
  }

  GraphCheckReport upper = Check(graph, {{"INPUT1", Interval::Of(0, 2)}});
  EXPECT_FALSE(upper.ok());
  EXPECT_TRUE(Flags(upper, "DIVIDE2", SingularityKind::kDivisionByZero)) << RenderGraphCheck(upper);
  EXPECT_TRUE(Flags(upper, "OUTPUT4", SingularityKind::kNaN));  // 0 * inf
  EXPECT_TRUE(Output(upper, "OUTPUT4").nan);
  EXPECT_FALSE(Output(upper, "OUTPUT4").infinite);
  EXPECT_FALSE(Flags(upper, "DIVIDE3", SingularityKind::kDivisionByZero));
  GraphCheckReport lower = Check(graph, {{"INPUT1", Interval::Of(-1, 0)}});
  EXPECT_TRUE(Flags(lower, "DIVIDE3", SingularityKind::kDivisionByZero)) << RenderGraphCheck(lower);
  EXPECT_FALSE(Flags(lower, "DIVIDE2", SingularityKind::kDivisionByZero));
  // The pole exactly at an end of the range counts.
  EXPECT_FALSE(Check(graph, {{"INPUT1", Interval::Of(1.5, 3)}}).ok());
}

TEST(IntervalAnalysisTest, Nan2TestIsFlaggedOnlyAroundItsPoles) {
  // OUTPUT = 1/(x + 0.5) * 1/(y - 0.5) with x = INPUT1 (DIVIDE3), y = INPUT2 (DIVIDE4).
  Graph graph = LoadFixture("nan2Test.yml");
  GraphCheckReport clean =
      Check(graph, {{"INPUT1", Interval::Of(0, 1)}, {"INPUT2", Interval::Of(0.6, 1)}});
  EXPECT_TRUE(clean.ok()) << RenderGraphCheck(clean);
  GraphCheckReport y_pole =
      Check(graph, {{"INPUT1", Interval::Of(0, 1)}, {"INPUT2", Interval::Of(0, 1)}});
  EXPECT_TRUE(Flags(y_pole, "DIVIDE4", SingularityKind::kDivisionByZero));
  EXPECT_FALSE(Flags(y_pole, "DIVIDE3", SingularityKind::kDivisionByZero));
  EXPECT_EQ(y_pole.singularities.size(), 2u) << RenderGraphCheck(y_pole);  // and NaN at OUTPUT5
  GraphCheckReport x_pole =
      Check(graph, {{"INPUT1", Interval::Of(-1, 0)}, {"INPUT2", Interval::Of(0.6, 1)}});
  EXPECT_TRUE(Flags(x_pole, "DIVIDE3", SingularityKind::kDivisionByZero));
  // Without ranges the inputs are unbounded, which contains both poles.
  GraphCheckReport unbounded = Check(graph, {});
  EXPECT_EQ(unbounded.unbounded_inputs.size(), 2u);
  EXPECT_TRUE(Flags(unbounded, "DIVIDE3", SingularityKind::kDivisionByZero));
  EXPECT_TRUE(Flags(unbounded, "DIVIDE4", SingularityKind::kDivisionByZero));
}

TEST(IntervalAnalysisTest, AcosTestDomain) {
  Graph graph = LoadFixture("acosTest.yml");
  GraphCheckReport inside = Check(graph, {{"INPUT1", Interval::Of(-1, 1)}});
  EXPECT_TRUE(inside.ok()) << RenderGraphCheck(inside);
  Interval out = Output(inside, "OUTPUT3");
  EXPECT_EQ(out.lo, 0);
  EXPECT_GE(out.hi, kPi);
  EXPECT_LT(out.hi, kPi + 1e-12);
  GraphCheckReport outside = Check(graph, {{"INPUT1", Interval::Of(-2, 0)}});
  EXPECT_TRUE(Flags(outside, "ACOS2", SingularityKind::kDomain)) << RenderGraphCheck(outside);
  EXPECT_TRUE(Output(outside, "OUTPUT3").nan);
}

TEST(IntervalAnalysisTest, RepeatedEdgesMakeSquaresExact) {
  // simpleTest: x^2 + y^2 on x in [-1, 2], y in [0, 1] is exactly [0, 5].
  GraphCheckReport report = Check(LoadFixture("simpleTest.yml"),
                                  {{"INPUT2", Interval::Of(-1, 2)}, {"INPUT4", Interval::Of(0, 1)}});
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(Output(report, "OUTPUT14"), Interval::Of(0, 5));
}

// x -> TYPE with the port's bias -> OUTPUT "out", as a one-node graph.
Graph Unary(const std::string& type, double bias = 0) {
  GraphBuilder builder;
  builder.Input(1, "x").Node(2, type, 1, MergeType::kSum, bias).Output(3, "out");
  builder.Edge(1, 2).Edge(2, 3);
  return builder.Build();
}

// x, y -> TYPE(x, y) -> OUTPUT "out".
Graph Binary(const std::string& type) {
  GraphBuilder builder;
  builder.Input(1, "x").Input(2, "y").Node(3, type, 2).Output(4, "out");
  builder.Edge(1, 3, 0).Edge(2, 3, 1).Edge(3, 4);
  return builder.Build();
}

TEST(IntervalAnalysisTest, KnownSingularPoints) {
  // sqrt(x - 1): singular below x = 1.
  EXPECT_TRUE(Flags(Check(Unary("SQRT", -1), {{"x", Interval::Of(0, 2)}}), "SQRT2",
                    SingularityKind::kDomain));
  GraphCheckReport sqrt_ok = Check(Unary("SQRT", -1), {{"x", Interval::Of(1, 5)}});
  EXPECT_TRUE(sqrt_ok.ok());
  EXPECT_EQ(Output(sqrt_ok, "out"), Interval::Of(0, 2));
  // asin(x): domain [-1, 1].
  EXPECT_TRUE(Flags(Check(Unary("ASIN"), {{"x", Interval::Of(0, 1.01)}}), "ASIN2",
                    SingularityKind::kDomain));
  EXPECT_TRUE(Check(Unary("ASIN"), {{"x", Interval::Of(-1, 1)}}).ok());
  // tan(x): a pole at pi/2.
  EXPECT_TRUE(Flags(Check(Unary("TAN"), {{"x", Interval::Of(0, 2)}}), "TAN2",
                    SingularityKind::kPole));
  GraphCheckReport tan_ok = Check(Unary("TAN"), {{"x", Interval::Of(0, 1)}});
  EXPECT_TRUE(tan_ok.ok());
  EXPECT_NEAR(Output(tan_ok, "out").hi, std::tan(1.0), 1e-15);
  // pow(x, y): negative base with a fractional exponent, 0 to a negative power, overflow.
  EXPECT_TRUE(Flags(Check(Binary("POW"), {{"x", Interval::Of(-1, 1)}, {"y", Interval::Point(0.5)}}),
                    "POW3", SingularityKind::kDomain));
  GraphCheckReport square =
      Check(Binary("POW"), {{"x", Interval::Of(-1, 1)}, {"y", Interval::Point(2)}});
  EXPECT_TRUE(square.ok());
  EXPECT_LE(Output(square, "out").lo, 0);
  EXPECT_GE(Output(square, "out").hi, 1);
  EXPECT_TRUE(Flags(Check(Binary("POW"), {{"x", Interval::Of(-1, 1)}, {"y", Interval::Point(-1)}}),
                    "POW3", SingularityKind::kDivisionByZero));
  EXPECT_TRUE(Flags(Check(Binary("POW"), {{"x", Interval::Point(10)}, {"y", Interval::Of(0, 400)}}),
                    "POW3", SingularityKind::kInfinity));
  EXPECT_TRUE(
      Check(Binary("POW"), {{"x", Interval::Of(0.5, 2)}, {"y", Interval::Of(-3, 3)}}).ok());
  // fmod(x, y) by zero.
  EXPECT_TRUE(Flags(Check(Binary("MOD"), {{"x", Interval::Of(0, 5)}, {"y", Interval::Of(-1, 1)}}),
                    "MOD3", SingularityKind::kDivisionByZero));
  EXPECT_TRUE(Check(Binary("MOD"), {{"x", Interval::Of(0, 5)}, {"y", Interval::Of(1, 2)}}).ok());
  // ATAN2 is defined everywhere (atan2(0, 0) = 0).
  EXPECT_TRUE(Check(Binary("ATAN2"), {{"x", Interval::Of(-1, 1)}, {"y", Interval::Of(-1, 1)}}).ok());
}

TEST(IntervalAnalysisTest, InfinityMinusInfinityIsNaNAtTheMerge) {
  // out = 1/x - 1/x over x in [-1, 1]: both dividers are singular and their sum may be NaN.
  GraphBuilder builder;
  builder.Input(1, "x").Node(2, "DIVIDE").Node(3, "DIVIDE").Node(4, "PIPE").Output(5, "out");
  builder.Edge(1, 2).Edge(1, 3).Edge(2, 4, 0, 1).Edge(3, 4, 0, -1).Edge(4, 5);
  GraphCheckReport report = Check(builder.Build(), {{"x", Interval::Of(-1, 1)}});
  EXPECT_TRUE(Flags(report, "DIVIDE2", SingularityKind::kDivisionByZero));
  EXPECT_TRUE(Flags(report, "DIVIDE3", SingularityKind::kDivisionByZero));
  EXPECT_TRUE(Flags(report, "PIPE4", SingularityKind::kNaN)) << RenderGraphCheck(report);
  EXPECT_TRUE(Output(report, "out").nan);
  // sin(1/x) on the same range: NaN from sin(inf).
  GraphBuilder sine;
  sine.Input(1, "x").Node(2, "DIVIDE").Node(3, "SIN").Output(4, "out");
  sine.Edge(1, 2).Edge(2, 3).Edge(3, 4);
  EXPECT_TRUE(Flags(Check(sine.Build(), {{"x", Interval::Of(-1, 1)}}), "SIN3",
                    SingularityKind::kNaN));
}

TEST(IntervalAnalysisTest, SelectorsPickTheBranchThatCanRun) {
  // out = x > 0 ? sqrt(x) : 0, but both branches are analysed: sqrt(x) is flagged whenever the
  // range has negative values (the evaluator computes both ports).
  GraphBuilder builder;
  builder.Input(1, "x").Node(2, "SQRT").Node(3, ">0", 3).Output(4, "out");
  builder.Edge(1, 2).Edge(1, 3, 0).Edge(2, 3, 1).Edge(3, 4);
  GraphCheckReport positive = Check(builder.Build(), {{"x", Interval::Of(1, 4)}});
  EXPECT_TRUE(positive.ok());
  EXPECT_EQ(Output(positive, "out"), Interval::Of(1, 2));
  GraphCheckReport mixed = Check(builder.Build(), {{"x", Interval::Of(-4, 4)}});
  EXPECT_TRUE(Flags(mixed, "SQRT2", SingularityKind::kDomain));
  EXPECT_EQ(Output(mixed, "out").lo, 0);  // the else port: no edge, default 0
  EXPECT_EQ(Output(mixed, "out").hi, 2);
}

TEST(IntervalAnalysisTest, RecurrentRangesReachAFixedPoint) {
  // A delay: out = x of the previous step (0 at first): hull of 0 and [2, 3].
  GraphBuilder delay;
  delay.Input(1, "x").Node(2, "PIPE").Output(3, "out").Edge(1, 2, 0, 1, true).Edge(2, 3);
  GraphCheckReport delayed = Check(delay.Build(), {{"x", Interval::Of(2, 3)}});
  EXPECT_EQ(Output(delayed, "out"), Interval::Of(0, 3));
  EXPECT_TRUE(delayed.widened.empty());
  // A bounded recurrence: h = tanh(h_prev + x) stays in [-1, 1].
  GraphBuilder bounded;
  bounded.Input(1, "x").Node(2, "TANH").Output(3, "out");
  bounded.Edge(1, 2).Edge(2, 2, 0, 1, true).Edge(2, 3);
  GraphCheckReport tanh = Check(bounded.Build(), {{"x", Interval::Of(0, 0.5)}});
  EXPECT_TRUE(tanh.ok()) << RenderGraphCheck(tanh);
  EXPECT_GE(Output(tanh, "out").lo, 0);
  EXPECT_LE(Output(tanh, "out").hi, 1);
  // A running sum grows without bound: widened to inf, and then a possible infinity is reported.
  GraphBuilder sum;
  sum.Input(1, "x").Node(2, "PIPE").Output(3, "out");
  sum.Edge(1, 2).Edge(2, 2, 0, 1, true).Edge(2, 3);
  GraphCheckReport growing = Check(sum.Build(), {{"x", Interval::Of(0, 1)}});
  EXPECT_EQ(growing.widened, std::vector<std::string>{"PIPE2"});
  EXPECT_EQ(Output(growing, "out").hi, INFINITY);
  EXPECT_EQ(Output(growing, "out").lo, 0);
}

// The output at random points of the ranges lies in its interval (or is NaN where NaN
// was reported possible): soundness against the evaluator.
TEST(IntervalAnalysisTest, EnclosesTheEvaluatorOnRandomPoints) {
  std::mt19937 rng(20240607);
  std::uniform_real_distribution<double> unit(0, 1);
  const std::vector<std::string> unary = {"PIPE", "DIVIDE", "SIN",  "ASIN",    "COS", "TAN",
                                          "ACOS", "TANH",   "ABS",  "SQRT",    "FSIGMOID"};
  const std::vector<std::string> binary = {"ATAN2", "POW", "MOD"};
  const std::vector<std::string> ternary = {">0", "==0"};
  const std::vector<MergeType> merges = {MergeType::kSum,  MergeType::kWeightedSum,
                                         MergeType::kProduct, MergeType::kMin,
                                         MergeType::kMax,  MergeType::kMedian,
                                         MergeType::kMean, MergeType::kNorm};
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    bool is_binary = trial % 4 == 2;
    bool is_ternary = trial % 4 == 3;
    std::string type = is_binary    ? binary[rng() % binary.size()]
                       : is_ternary ? ternary[rng() % ternary.size()]
                                    : unary[rng() % unary.size()];
    MergeType merge = merges[rng() % merges.size()];
    double bias = std::round((unit(rng) * 4 - 2) * 4) / 4;
    GraphBuilder builder;
    builder.Input(1, "x").Input(2, "y").Node(3, type, is_binary ? 2 : is_ternary ? 3 : 1, merge,
                                             bias, 0.5);
    builder.Output(4, "out").Edge(3, 4);
    // Port 0 takes x twice (w = 1 and 0.5) and y once (w = -1); port 1 takes y, port 2 2x.
    builder.Edge(1, 3, 0, 1).Edge(1, 3, 0, 0.5).Edge(2, 3, 0, -1);
    if (is_binary || is_ternary) builder.Edge(2, 3, 1, 1);
    if (is_ternary) builder.Edge(1, 3, 2, 2);
    Graph graph = builder.Build();
    double x_lo = unit(rng) * 6 - 3;
    double y_lo = unit(rng) * 6 - 3;
    Interval x = Interval::Of(x_lo, x_lo + unit(rng) * 3);
    Interval y = Interval::Of(y_lo, y_lo + unit(rng) * 3);
    GraphCheckReport report = Check(graph, {{"x", x}, {"y", y}});
    Interval out = Output(report, "out");
    auto evaluator = GraphEvaluator::Create(graph);
    ASSERT_TRUE(evaluator.ok());
    for (int sample = 0; sample < 50; ++sample) {
      double xv = x.lo + (x.hi - x.lo) * unit(rng);
      double yv = y.lo + (y.hi - y.lo) * unit(rng);
      if (sample == 0) xv = x.lo, yv = y.hi;  // the corners too
      if (sample == 1) xv = x.hi, yv = y.lo;
      double v = evaluator->Step({{"x", xv}, {"y", yv}})->at("out");
      if (std::isnan(v)) {
        EXPECT_TRUE(out.nan) << type << " x=" << xv << " y=" << yv << " " << out.ToString();
      } else if (std::isinf(v)) {
        EXPECT_TRUE(out.infinite) << type << " x=" << xv << " y=" << yv << " " << out.ToString();
      } else {
        // The evaluator rounds each step; allow a few ulps of the value.
        double slack = 1e-12 * std::max(1.0, std::fabs(v));
        EXPECT_GE(v, out.lo - slack) << type << " " << MergeTypeName(merge) << " x=" << xv
                                     << " y=" << yv << " " << out.ToString();
        EXPECT_LE(v, out.hi + slack) << type << " " << MergeTypeName(merge) << " x=" << xv
                                     << " y=" << yv << " " << out.ToString();
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 400 * 50);
}

TEST(IntervalAnalysisTest, RenderAndErrors) {
  Graph graph = LoadFixture("nanTest.yml");
  std::string failed = RenderGraphCheck(Check(graph, {{"INPUT1", Interval::Of(0, 2)}}));
  EXPECT_NE(failed.find("DIVIDE2 (id 2, DIVIDE) division_by_zero"), std::string::npos) << failed;
  EXPECT_NE(failed.find("FAILED: 2 possible singularities"), std::string::npos) << failed;
  std::string ok = RenderGraphCheck(Check(graph, {{"INPUT1", Interval::Of(0, 1)}}));
  EXPECT_NE(ok.find("INPUT1 in [0, 1]"), std::string::npos) << ok;
  EXPECT_NE(ok.find("ok: no singularities"), std::string::npos) << ok;
  EXPECT_EQ(CheckGraph(graph, {{"nope", Interval::Of(0, 1)}}).status().code(),
            StatusCode::kUnprocessable);
  EXPECT_EQ(CheckGraph(graph, {{"INPUT1", {2, 1, false, false}}}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckGraph(graph, {{"INPUT1", Interval::Point(INFINITY)}}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(IntervalAnalysisTest, StatusForDeclaredRanges) {
  Graph graph = LoadFixture("acosTest.yml");
  GraphCheckReport inside = Check(graph, {{"INPUT1", Interval::Of(-1, 1)}});
  EXPECT_TRUE(GraphCheckStatus(inside).ok());
  EXPECT_TRUE(GraphCheckStatus(inside, {{"OUTPUT3", Interval::Of(0, 3.2)}}).ok());
  Status narrow = GraphCheckStatus(inside, {{"OUTPUT3", Interval::Of(0, 3)}});
  EXPECT_EQ(narrow.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(narrow.details().at("output"), "OUTPUT3");
  EXPECT_FALSE(GraphCheckStatus(inside, {{"INPUT1", Interval::Of(0, 1)}}).ok());
  Status singular = GraphCheckStatus(Check(graph, {{"INPUT1", Interval::Of(-2, 0)}}));
  EXPECT_EQ(singular.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(singular.details().at("node"), "ACOS2");
  EXPECT_EQ(singular.details().at("kind"), "domain");
}

TEST(IntervalAnalysisTest, ParseInputRange) {
  auto range = ParseInputRange("INPUT1=-1.5:2");
  ASSERT_TRUE(range.ok());
  EXPECT_EQ(range->first, "INPUT1");
  EXPECT_EQ(range->second, Interval::Of(-1.5, 2));
  EXPECT_EQ(ParseInputRange("a=-2:-1")->second, Interval::Of(-2, -1));
  EXPECT_EQ(ParseInputRange("a=-inf:inf")->second, Interval::Entire());
  EXPECT_EQ(ParseInputRange("walking_speed.SpeedX=3")->second, Interval::Point(3));
  EXPECT_EQ(ParseInputRange("a").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseInputRange("a=x:1").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseInputRange("a=2:1").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseInputRange("a=nan:1").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bblib
