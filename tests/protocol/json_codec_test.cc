// The HTTP body codecs of SPEC section 5: round trips and every bad-input path.
#include "protocol/json_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

std::string Field(const Status& status) {
  auto it = status.details().find("field");
  return it == status.details().end() ? "" : it->second;
}

TEST(SchemaJsonTest, ShippedHexapodSchemaIsTheReferenceCaseBase) {
  std::string text = testing::ReadFile(std::string(BBLIB_SOURCE_DIR) + "/data/hexapod.schema.json");
  Result<Schema> schema = DecodeSchemaJson(text);
  ASSERT_TRUE(schema.ok()) << schema.status().ToString();
  EXPECT_EQ(*schema, ReferenceHexapodSchema());
  EXPECT_TRUE(schema->Differences(ReferenceHexapodSchema()).empty());
}

TEST(SchemaJsonTest, RoundTripsWithAliasesKindsAndOptima) {
  Schema schema = ReferenceHexapodSchema();
  schema.state[3].aliases = {"terrain roughness"};
  schema.state[1].weight = 0.25;
  std::string text = EncodeSchemaJson(schema);
  Result<Schema> back = DecodeSchemaJson(text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, schema);
  EXPECT_EQ(EncodeSchemaJson(*back), text);
  EXPECT_NE(text.find("\"aliases\":[\"power consumption\"]"), std::string::npos);
  EXPECT_NE(text.find("\"optimum\":\"min\""), std::string::npos);
}

TEST(SchemaJsonTest, SchemaViolationsAre422WithTheField) {
  std::string text = EncodeSchemaJson(ReferenceHexapodSchema());
  std::string bad = text;
  bad.replace(bad.find("\"step\":0.02"), 11, "\"step\":-1");
  Status status = DecodeSchemaJson(bad).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/state_features/0/step");

  std::string kind = text;
  kind.replace(kind.find("\"kind\":\"action\""), 15, "\"kind\":\"fast\"");
  status = DecodeSchemaJson(kind).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/performance_features/0/kind");
  EXPECT_NE(status.message().find("unknown kind 'fast'"), std::string::npos);
}

TEST(SchemaJsonTest, WrongTypesAndUnknownFieldsAre400WithTheField) {
  Status status =
      DecodeSchemaJson(R"({"name": "x", "state_features": {}, "performance_features": []})")
          .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/state_features");
  EXPECT_NE(status.message().find("expected an array, got an object"), std::string::npos);

  status = DecodeSchemaJson(
               R"({"name": "x", "state_features": [{"name": "a", "min": "0", "max": 1, "step": 1}],
                   "performance_features": []})")
               .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/state_features/0/min");

  status = DecodeSchemaJson(R"({"name": "x", "colour": 1, "state_features": []})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/colour");
  EXPECT_NE(status.message().find("unknown field"), std::string::npos);

  status = DecodeSchemaJson(R"({"state_features": []})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/name");
  EXPECT_NE(status.message().find("missing field"), std::string::npos);
}

TEST(JsonParseTest, MalformedJsonNanInfinityAndDuplicateKeysAre400) {
  for (const char* text : {"{\"name\": ", "{\"name\": NaN}", "{\"name\": Infinity}",
                           "{\"name\": -Infinity}", "[1, 2,]", "{} {}", ""}) {
    Status status = DecodeSchemaJson(text).status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(status.message().find("malformed JSON"), std::string::npos) << text;
  }
  Status status = DecodeSchemaJson(R"({"name": "a", "name": "b"})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("duplicate key 'name'"), std::string::npos);
  // A literal that overflows a double is refused by the parser.
  status =
      DecodeSchemaJson(
          R"({"name": "x", "state_features": [{"name": "a", "min": 1e999, "max": 1, "step": 1}],
                   "performance_features": []})")
          .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("number overflow parsing '1e999'"), std::string::npos)
      << status.ToString();
  EXPECT_EQ(status.details().at("field"), "/state_features/0/min");
}

TEST(JsonParseTest, DeepNestingIsRefusedWhileParsing) {
  std::string deep(100000, '[');
  deep += std::string(100000, ']');
  Status status = DecodeSchemaJson(deep).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("nesting deeper than 64"), std::string::npos);
  std::string objects;
  for (int i = 0; i < 5000; ++i) objects += "{\"a\":";
  objects += "1" + std::string(5000, '}');
  status = DecodeBehaviorJson(objects).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("nesting"), std::string::npos);
}

TEST(BehaviorJsonTest, ParameterBehaviorRoundTrips) {
  const char* text = R"({"name": "planar_pattern", "type": "parameter", "aliases": ["pp"],
    "parameters": {"walking_speed": {"SpeedX": 50, "LengthFactor": 0.51}, "posture": {"BodyHeight": 0.26}}})";
  Result<Behavior> behavior = DecodeBehaviorJson(text);
  ASSERT_TRUE(behavior.ok()) << behavior.status().ToString();
  EXPECT_EQ(behavior->name, "planar_pattern");
  EXPECT_EQ(behavior->kind, BehaviorKind::kParameter);
  EXPECT_EQ(behavior->aliases, std::vector<std::string>{"pp"});
  ParameterMap expected = {{"walking_speed.SpeedX", 50},
                           {"walking_speed.LengthFactor", 0.51},
                           {"posture.BodyHeight", 0.26}};
  EXPECT_EQ(behavior->parameters, expected);
  std::string encoded = EncodeBehaviorJson(*behavior);
  EXPECT_NE(encoded.find("\"hash\":\"" + behavior->Hash() + "\""), std::string::npos);
  Result<Behavior> back = DecodeBehaviorJson(encoded);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->parameters, behavior->parameters);
  EXPECT_EQ(back->aliases, behavior->aliases);
  EXPECT_EQ(EncodeBehaviorJson(*back), encoded);
}

TEST(BehaviorJsonTest, BadParametersNameTheField) {
  Status status =
      DecodeBehaviorJson(
          R"({"name": "p", "type": "parameter", "parameters": {"walking_speed": {"SpeedX": "fast"}}})")
          .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/parameters/walking_speed/SpeedX");

  status = DecodeBehaviorJson(R"({"name": "p", "type": "parameter", "parameters": {"a.b": 1}})")
               .status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/parameters/a.b");

  status =
      DecodeBehaviorJson(R"({"name": "p", "type": "neural", "parameters": {"a": 1}})").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/type");

  status =
      DecodeBehaviorJson(R"({"name": "", "type": "parameter", "parameters": {"a": 1}})").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/name");

  status = DecodeBehaviorJson(R"({"name": "p", "type": "parameter", "parameters": []})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/parameters");
}

TEST(BehaviorJsonTest, GraphBehaviorInBothDialectsRoundTrips) {
  for (const char* fixture : {"simpleTest.yml", "gui_test_graph.yml"}) {
    std::string yaml = testing::ReadFile(std::string(BBLIB_TEST_DATA_DIR) + "/bagel/" + fixture);
    // The Bagel YAML text as a JSON string (the decoder accepts it besides an object).
    std::string quoted;
    for (char c : yaml) {
      if (c == '"' || c == '\\') quoted.push_back('\\');
      if (c == '\n') {
        quoted += "\\n";
      } else {
        quoted.push_back(c);
      }
    }
    Result<Behavior> behavior = DecodeBehaviorJson(ComposeJsonObject(
        {{"name", "\"topology_0\""}, {"type", "\"graph\""}, {"graph", "\"" + quoted + "\""}}));
    ASSERT_TRUE(behavior.ok()) << fixture << ": " << behavior.status().ToString();
    EXPECT_EQ(behavior->kind, BehaviorKind::kGraph);
    std::string encoded = EncodeBehaviorJson(*behavior);
    EXPECT_NE(encoded.find("\"graph\":{"), std::string::npos) << encoded;
    Result<Behavior> back = DecodeBehaviorJson(encoded);
    ASSERT_TRUE(back.ok()) << fixture << ": " << back.status().ToString();
    EXPECT_EQ(back->graph, behavior->graph) << fixture;
    EXPECT_EQ(back->Hash(), behavior->Hash());
    EXPECT_EQ(EncodeBehaviorJson(*back), encoded);
  }
}

TEST(BehaviorJsonTest, GraphObjectInTheIndexKeyedDialect) {
  const char* text = R"({"name": "g", "type": "graph", "graph": {
    "nodes": [{"id": 1, "type": "INPUT", "inputs": [{"idx": 0, "bias": 0, "default": 0, "type": "SUM"}]},
              {"id": 2, "type": "OUTPUT", "inputs": [{"idx": 0, "bias": 0, "default": 0, "type": "SUM"}]}],
    "edges": [{"fromNodeId": 1, "fromNodeOutputIdx": 0, "toNodeId": 2, "toNodeInputIdx": 0, "weight": 0.5}]}})";
  Result<Behavior> behavior = DecodeBehaviorJson(text);
  ASSERT_TRUE(behavior.ok()) << behavior.status().ToString();
  ASSERT_EQ(behavior->graph.nodes.size(), 2u);
  ASSERT_EQ(behavior->graph.edges.size(), 1u);
  EXPECT_EQ(behavior->graph.edges[0].weight, 0.5);
  Result<Behavior> back = DecodeBehaviorJson(EncodeBehaviorJson(*behavior));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->graph, behavior->graph);
}

TEST(BehaviorJsonTest, GraphErrorsAreRootedAtTheGraphField) {
  Status status = DecodeBehaviorJson(R"({"name": "g", "type": "graph", "graph": 3})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/graph");
  status =
      DecodeBehaviorJson(
          R"({"name": "g", "type": "graph", "graph": {"nodes": [{"id": 1, "type": "WARP"}], "edges": []}})")
          .status();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(Field(status).rfind("/graph", 0), 0u) << status.ToString();
}

TEST(ConfigurationJsonTest, RoundTripsAndValidates) {
  const char* text =
      R"({"name": "planar_rigid_test3", "topology": "topology_0", "merge_type": "wta",
                         "behaviors": {"planar_pattern": 1, "b2": 0.5}})";
  Result<ConfigurationSpec> spec = DecodeConfigurationJson(text);
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_EQ(spec->topology, "topology_0");
  ASSERT_EQ(spec->behaviors.size(), 2u);
  EXPECT_EQ(spec->behaviors[0], (std::pair<std::string, double>{"b2", 0.5}));
  std::string encoded = EncodeConfigurationJson(*spec);
  Result<ConfigurationSpec> back = DecodeConfigurationJson(encoded);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->behaviors, spec->behaviors);
  EXPECT_EQ(back->merge_type, "wta");
  EXPECT_EQ(EncodeConfigurationJson(*back), encoded);

  Result<ConfigurationSpec> none =
      DecodeConfigurationJson(R"({"name": "c", "topology": null, "behaviors": {"a": 1}})");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->topology.empty());
  EXPECT_NE(EncodeConfigurationJson(*none).find("\"topology\":null"), std::string::npos);

  Status status =
      DecodeConfigurationJson(R"({"name": "c", "merge_type": "vote", "behaviors": {"a": 1}})")
          .status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/merge_type");
  status = DecodeConfigurationJson(R"({"name": "c", "behaviors": {"a/b": -1}})").status();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(Field(status), "/behaviors/a~1b");
  status = DecodeConfigurationJson(R"({"name": "c", "behaviors": {"a": "1"}})").status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/behaviors/a");
  status = DecodeConfigurationJson(R"({"name": "c", "behaviors": {}})").status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/behaviors");
}

TEST(ErrorJsonTest, CarriesCodeMessageAndDetails) {
  Status status = Unprocessable("unknown feature 'x'", "/state/x").With("index", "3");
  EXPECT_EQ(EncodeErrorJson(status),
            R"({"error":{"code":"unprocessable","details":{"field":"/state/x","index":"3"},)"
            R"("message":"unknown feature 'x'"}})");
  EXPECT_EQ(EncodeErrorJson(Internal("boom")),
            R"({"error":{"code":"internal","details":{},"message":"boom"}})");
}

TEST(ComposeJsonTest, SortsMembersAndJoinsItems) {
  EXPECT_EQ(ComposeJsonObject({{"b", "1"}, {"a", "[2]"}}), R"({"a":[2],"b":1})");
  EXPECT_EQ(ComposeJsonArray({"1", "{}"}), "[1,{}]");
  EXPECT_EQ(ComposeJsonArray({}), "[]");
}

}  // namespace
}  // namespace bblib
