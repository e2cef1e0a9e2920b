#include "core/behavior.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/configuration.h"
#include "core/experience.h"

namespace bblib {
namespace {

Behavior Pattern(const std::string& name) {
  Behavior b;
  b.name = name;
  b.parameters = {{"walking_speed.SpeedX", 50},
                  {"walking_speed.LengthFactor", 0.51},
                  {"posture.BodyHeight", 0.26},
                  {"posture.BodyLean", 10.0}};
  return b;
}

TEST(BehaviorTest, CanonicalJsonIsNestedAndSorted) {
  EXPECT_EQ(Pattern("p").CanonicalJson(),
            "{\"parameters\":{\"posture\":{\"BodyHeight\":0.26,\"BodyLean\":10},"
            "\"walking_speed\":{\"LengthFactor\":0.51,\"SpeedX\":50}},\"type\":\"parameter\"}");
}

TEST(BehaviorTest, HashIgnoresTheNameButNotTheContent) {
  EXPECT_EQ(Pattern("a").Hash(), Pattern("b").Hash());
  Behavior other = Pattern("a");
  other.parameters["posture.BodyHeight"] = 0.27;
  EXPECT_NE(other.Hash(), Pattern("a").Hash());
  EXPECT_EQ(Pattern("a").Hash().size(), 64u);
}

TEST(BehaviorTest, SegmentOrderNotByteOrder) {
  // "a.b" sorts after "a_c" as bytes ('.' < '_' is false: '.'=46 < '_'=95), groups stay whole.
  Behavior b;
  b.name = "x";
  b.parameters = {{"a.b", 1}, {"a_c", 2}, {"a.d", 3}};
  EXPECT_EQ(ParametersCanonicalJson(b.parameters), "{\"a\":{\"b\":1,\"d\":3},\"a_c\":2}");
}

TEST(BehaviorTest, ValidationNamesTheParameter) {
  Behavior b = Pattern("p");
  b.parameters["posture.BodyLean"] = NAN;
  Status st = b.Validate();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.details().at("field"), "/parameters/posture/BodyLean");
  Behavior clash = Pattern("p");
  clash.parameters["posture"] = 1;
  EXPECT_EQ(clash.Validate().code(), StatusCode::kUnprocessable);
  Behavior unnamed = Pattern("");
  EXPECT_EQ(unnamed.Validate().details().at("field"), "/name");
}

TEST(BehaviorTest, RangesComeFromTheSchema) {
  Schema schema = ReferenceHexapodSchema();
  Behavior b = Pattern("p");
  EXPECT_TRUE(b.CheckRanges(schema).ok());
  b.parameters["walking_speed.SpeedX"] = 500;
  Status st = b.CheckRanges(schema);
  EXPECT_EQ(st.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(st.details().at("field"), "/parameters/walking_speed.SpeedX");
}

TEST(BehaviorTest, RenameRuleUsesEightHexDigits) {
  EXPECT_EQ(RenamedName("planar", "0123456789abcdef"), "planar~01234567");
}

Graph SquareSum() {
  // x^2 + y^2 as in simpleTest.yml: two PRODUCT pipes fed twice each.
  Graph g;
  auto input = [](std::int64_t id) {
    return GraphNode{id, "INPUT" + std::to_string(id), "INPUT", {{"in1", 0, 0, MergeType::kSum}},
                     {"out1"}, ""};
  };
  auto pipe = [](std::int64_t id) {
    return GraphNode{id, "PIPE" + std::to_string(id), "PIPE",
                     {{"in1", 1, 0, MergeType::kProduct}}, {"out1"}, ""};
  };
  g.nodes = {{14, "OUTPUT14", "OUTPUT", {{"in1", 0, 0, MergeType::kSum}}, {}, ""},
             pipe(8), input(2), pipe(10), input(4)};
  g.edges = {{8, 0, 14, 0, 1, false}, {2, 0, 8, 0, 1, false}, {2, 0, 8, 0, 1, false},
             {10, 0, 14, 0, 1, false}, {4, 0, 10, 0, 1, false}, {4, 0, 10, 0, 1, false}};
  g.Canonicalize();
  return g;
}

TEST(GraphTest, ValidGraphAndRepeatedEdgesCount) {
  Graph g = SquareSum();
  EXPECT_TRUE(g.Validate().ok()) << g.Validate().ToString();
  Graph fewer = g;
  fewer.edges.pop_back();
  Behavior a{"g", {}, BehaviorKind::kGraph, {}, g};
  Behavior b{"g", {}, BehaviorKind::kGraph, {}, fewer};
  EXPECT_NE(a.Hash(), b.Hash());  // repeated edges are part of the identity
  Graph shuffled = g;
  std::swap(shuffled.edges[0], shuffled.edges[4]);
  std::swap(shuffled.nodes[0], shuffled.nodes[3]);
  shuffled.Canonicalize();
  EXPECT_EQ(shuffled.CanonicalJson(), g.CanonicalJson());
}

TEST(GraphTest, StrictStructureErrors) {
  {
    Graph g = SquareSum();
    g.edges.push_back({99, 0, 14, 0, 1, false});
    Status st = g.Validate();
    EXPECT_EQ(st.code(), StatusCode::kUnprocessable);
    EXPECT_NE(st.message().find("unknown node 99"), std::string::npos);
  }
  {
    Graph g = SquareSum();
    g.nodes[0].type = "FOO";
    EXPECT_NE(g.Validate().message().find("unknown node type"), std::string::npos);
  }
  {
    Graph g = SquareSum();
    g.edges.push_back({2, 0, 14, 3, 1, false});  // OUTPUT has one input
    EXPECT_NE(g.Validate().message().find("to input 3"), std::string::npos);
  }
  {
    Graph g = SquareSum();
    g.edges.push_back({14, 0, 8, 0, 1, false});  // OUTPUT has no outputs
    EXPECT_EQ(g.Validate().code(), StatusCode::kUnprocessable);
  }
  {
    Graph g = SquareSum();
    g.edges.push_back({8, 0, 10, 0, 1, false});
    g.edges.push_back({10, 0, 8, 0, 1, false});  // a cycle without ignore_for_sort
    EXPECT_NE(g.Validate().message().find("cycle"), std::string::npos);
    g.edges.back().ignore_for_sort = true;  // a recurrent edge breaks it
    EXPECT_TRUE(g.Validate().ok());
  }
}

TEST(ConfigurationTest, ValidatesAndHashesByContent) {
  ConfigurationSpec spec{"c", {}, "", {{"p", 1}}, "wta"};
  EXPECT_TRUE(spec.Validate().ok());
  spec.merge_type = "blend";
  EXPECT_EQ(spec.Validate().details().at("field"), "/merge_type");
  spec.merge_type = "wta";
  spec.behaviors.push_back({"p", 2});
  EXPECT_EQ(spec.Validate().details().at("field"), "/behaviors/p");
  Configuration a{"a", "", {{"h1", 1}}, "wta"};
  Configuration b{"b", "", {{"h1", 1}}, "wta"};
  Configuration c{"a", "t", {{"h1", 1}}, "wta"};
  EXPECT_EQ(a.Hash(), b.Hash());
  EXPECT_NE(a.Hash(), c.Hash());
}

TEST(ExperienceTest, ValidationAndDigest) {
  Schema schema = ReferenceHexapodSchema();
  Experience e;
  e.experience_id = "op3-1";
  e.configuration = "c";
  e.setup = "sim";
  e.source = "op3";
  e.state = {0.04, 3, -1, 0.12};
  e.performance.assign(10, PerformanceValue{1.0, 0.5});
  EXPECT_TRUE(e.Validate(schema, true).ok());
  std::string digest = e.ContentDigest(schema, "h");
  Experience same = e;
  same.experience_id = "other";
  same.committed_at_ms = 5;
  EXPECT_EQ(same.ContentDigest(schema, "h"), digest);
  Experience changed = e;
  changed.performance[2].mean = 2;
  EXPECT_NE(changed.ContentDigest(schema, "h"), digest);
  Experience missing = e;
  missing.state[1] = kAbsent;
  EXPECT_EQ(missing.Validate(schema, true).details().at("field"), "/state/slope_x");
  EXPECT_TRUE(missing.Validate(schema, false).ok());
  Experience infinite = e;
  infinite.performance[0].mean = INFINITY;
  EXPECT_EQ(infinite.Validate(schema, true).code(), StatusCode::kInvalidArgument);
  Experience bad_setup = e;
  bad_setup.setup = "sim:";
  EXPECT_EQ(bad_setup.Validate(schema, true).details().at("field"), "/setup");
  EXPECT_TRUE(SetupMatches("sim", "sim:ode-v1"));
  EXPECT_TRUE(SetupMatches("sim", "sim"));
  EXPECT_FALSE(SetupMatches("sim", "simulator"));
  EXPECT_FALSE(SetupMatches("sim", "real"));
}


// The digest is an experience's identity in every library (duplicates, merges): its bytes may
// never change. Pinned on values that exercise each branch of the canonical text: escapes in the
// setup and source, a missing state value and a missing performance mean (both left out), a
// missing cycle std (null), -0 (written 0), exponents, integral and 17-digit values.
TEST(ExperienceTest, ContentDigestIsPinned) {
  Schema schema = ReferenceHexapodSchema();
  Experience e;
  e.experience_id = "pin-1";
  e.configuration = "c";
  e.setup = "sim:\"quoted\"\\tab\t";
  e.source = "op\n3\x01";
  e.state = {0.04, kAbsent, -0.0, 1e-7};
  e.performance.assign(10, PerformanceValue{1.0, 0.5});
  e.performance[1] = PerformanceValue{kAbsent, kAbsent};
  e.performance[2] = PerformanceValue{-123.456789012345678, kAbsent};
  e.performance[3] = PerformanceValue{2.5e21, 0.1 + 0.2};
  e.outcome = Outcome::kFailure;
  EXPECT_EQ(e.ContentDigest(schema, "h\"ash"),
            "50b7e70fee7c7b030d6b8d5841ee1f5d42615a44fe742b1692d639108845f9ed");
  Experience plain;
  plain.setup = "real";
  plain.source = "s";
  plain.state = {0.1, 2, 3, 0.25};
  plain.performance.assign(10, PerformanceValue{45.2, 3.1});
  EXPECT_EQ(plain.ContentDigest(schema, std::string(64, 'a')),
            "def637979fbc6b644adfceb49d592c838c37ede2719c680e789402eb1ec115b6");
}

}  // namespace
}  // namespace bblib
