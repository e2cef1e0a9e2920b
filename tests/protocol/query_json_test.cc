// The query body and the answer as JSON (SPEC section 5): decoding, strict errors, round trips.
#include "protocol/query_json.h"

#include <gtest/gtest.h>

#include <string>

namespace bblib {
namespace {

const Schema kSchema = ReferenceHexapodSchema();

constexpr const char* kSpecQuery = R"({"state": {"step_hazard": 0.1, "slope_x": {"value": 5, "weight": 0.5}, "slope_y": 0, "roughness": 0.2},
 "task": {"velocity_x": {"value": 150, "weight": 0.8}, "turn_rate": {"value": 0, "weight": 1},
          "velocity_y": {"value": 0, "weight": 0.2}, "dsa": {"weight": 0.1}, "epd": {"weight": 0.1}},
 "setups": ["sim", "real"], "prefer_real": true, "k": 5, "min_relative_similarity": 0.0,
 "missing": "safe", "criticize": true, "max_failure_rate": 0.2, "ballpark": "best", "seed": 7})";

void ExpectError(const std::string& body, StatusCode code, const std::string& field) {
  auto decoded = DecodeQuery(body, kSchema);
  ASSERT_FALSE(decoded.ok()) << body;
  EXPECT_EQ(decoded.status().code(), code) << body << ": " << decoded.status().ToString();
  if (!field.empty()) {
    ASSERT_TRUE(decoded.status().details().count("field")) << decoded.status().ToString();
    EXPECT_EQ(decoded.status().details().at("field"), field) << body;
  }
}

TEST(QueryJsonTest, DecodesTheSpecQuery) {
  auto q = DecodeQuery(kSpecQuery, kSchema);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  ASSERT_EQ(q->state.size(), 4u);
  // Object keys come sorted: roughness, slope_x, slope_y, step_hazard.
  EXPECT_EQ(q->state[1].feature, static_cast<std::size_t>(kSchema.FindState("slope_x")));
  EXPECT_EQ(q->state[1].value, 5);
  EXPECT_EQ(q->state[1].weight, 0.5);
  EXPECT_EQ(q->state[3].weight, 1);  // the schema's default weight
  ASSERT_EQ(q->task.size(), 5u);
  const TaskTerm* dsa = nullptr;
  for (const auto& t : q->task) {
    if (t.feature == static_cast<std::size_t>(kSchema.FindPerformance("dsa"))) dsa = &t;
  }
  ASSERT_NE(dsa, nullptr);
  EXPECT_FALSE(dsa->value.has_value());
  EXPECT_EQ(dsa->weight, 0.1);
  EXPECT_EQ(q->setups, (std::vector<std::string>{"sim", "real"}));
  EXPECT_EQ(q->k, 5);
  EXPECT_EQ(q->seed, 7u);
  EXPECT_EQ(q->ballpark, BallparkMethod::kBest);
}

TEST(QueryJsonTest, DefaultsAliasesAndPlainNumbers) {
  auto q = DecodeQuery(R"({"task": {"Power Consumption": 100, "velocity x": 3}})", kSchema);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  EXPECT_TRUE(q->state.empty());
  ASSERT_EQ(q->task.size(), 2u);
  EXPECT_EQ(q->task[0].feature, static_cast<std::size_t>(kSchema.FindPerformance("power")));
  EXPECT_EQ(*q->task[0].value, 100);
  EXPECT_EQ(q->task[0].weight, 1);
  QueryRequest defaults;
  EXPECT_EQ(q->k, defaults.k);
  EXPECT_EQ(q->prefer_real, true);
  EXPECT_EQ(q->criticize, true);
  EXPECT_EQ(q->max_failure_rate, 0.2);
  EXPECT_EQ(q->missing, MissingPolicy::kSafe);
  EXPECT_TRUE(q->setups.empty());
  auto other = DecodeQuery(R"({"ballpark": "average", "missing": "curious", "seed": 18446744073})", kSchema);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->ballpark, BallparkMethod::kAverage);
  EXPECT_EQ(other->missing, MissingPolicy::kCurious);
  EXPECT_EQ(other->seed, 18446744073u);
}

TEST(QueryJsonTest, MalformedAndWrongTypesAre400) {
  ExpectError("{", StatusCode::kInvalidArgument, "");
  ExpectError("[1]", StatusCode::kInvalidArgument, "");
  ExpectError(std::string(200, '[') + std::string(200, ']'), StatusCode::kInvalidArgument, "");
  ExpectError(R"({"k": "5"})", StatusCode::kInvalidArgument, "/k");
  ExpectError(R"({"k": 2.5})", StatusCode::kInvalidArgument, "/k");
  ExpectError(R"({"seed": -1})", StatusCode::kInvalidArgument, "/seed");
  ExpectError(R"({"state": []})", StatusCode::kInvalidArgument, "/state");
  ExpectError(R"({"state": {"slope_x": "flat"}})", StatusCode::kInvalidArgument, "/state/slope_x");
  ExpectError(R"({"state": {"slope_x": {"weight": 1}}})", StatusCode::kInvalidArgument,
              "/state/slope_x/value");
  ExpectError(R"({"state": {"slope_x": {"value": 1, "wieght": 1}}})", StatusCode::kInvalidArgument,
              "/state/slope_x/wieght");
  ExpectError(R"({"task": {"epd": {"weight": true}}})", StatusCode::kInvalidArgument, "/task/epd/weight");
  ExpectError(R"({"state": {"slope_x": 1e999}})", StatusCode::kInvalidArgument, "");  // overflow
  ExpectError(R"({"prefer_real": 1})", StatusCode::kInvalidArgument, "/prefer_real");
  ExpectError(R"({"setups": [3]})", StatusCode::kInvalidArgument, "/setups/0");
  ExpectError(R"({"sate": {}})", StatusCode::kInvalidArgument, "/sate");
  ExpectError(R"({"k": 1, "k": 2})", StatusCode::kInvalidArgument, "");
}

TEST(QueryJsonTest, SchemaBreachesAre422NamingTheField) {
  ExpectError(R"({"state": {"nonsense": 1}})", StatusCode::kUnprocessable, "/state/nonsense");
  ExpectError(R"({"task": {"warp_factor": 1}})", StatusCode::kUnprocessable, "/task/warp_factor");
  ExpectError(R"({"task": {"power": 1, "power consumption": 2}})", StatusCode::kUnprocessable,
              "/task/power consumption");
  ExpectError(R"({"task": {"velocity_x": {"weight": 1}}})", StatusCode::kUnprocessable,
              "/task/velocity_x/value");
  ExpectError(R"({"state": {"slope_x": {"value": 1, "weight": -0.5}}})", StatusCode::kUnprocessable,
              "/state/slope_x/weight");
  ExpectError(R"({"k": 0})", StatusCode::kUnprocessable, "/k");
  ExpectError(R"({"min_relative_similarity": 1.5})", StatusCode::kUnprocessable,
              "/min_relative_similarity");
  ExpectError(R"({"max_failure_rate": -0.1})", StatusCode::kUnprocessable, "/max_failure_rate");
  ExpectError(R"({"missing": "brave"})", StatusCode::kUnprocessable, "/missing");
  ExpectError(R"({"ballpark": "median"})", StatusCode::kUnprocessable, "/ballpark");
  ExpectError(R"({"setups": []})", StatusCode::kUnprocessable, "/setups");
  ExpectError(R"({"setups": ["sim/x"]})", StatusCode::kUnprocessable, "/setups/0");
}

TEST(QueryJsonTest, QueryRoundTrips) {
  auto q = DecodeQuery(kSpecQuery, kSchema);
  ASSERT_TRUE(q.ok());
  std::string encoded = EncodeQuery(*q, kSchema);
  auto back = DecodeQuery(encoded, kSchema);
  ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << encoded;
  EXPECT_EQ(EncodeQuery(*back, kSchema), encoded);
  ASSERT_EQ(back->state.size(), q->state.size());
  for (std::size_t i = 0; i < q->state.size(); ++i) {
    EXPECT_EQ(back->state[i].feature, q->state[i].feature);
    EXPECT_EQ(back->state[i].value, q->state[i].value);
    EXPECT_EQ(back->state[i].weight, q->state[i].weight);
  }
  EXPECT_EQ(back->seed, q->seed);
  EXPECT_EQ(back->setups, q->setups);
}

Answer SampleAnswer() {
  Answer a;
  Choice choice;
  choice.configuration = "planar_rigid_test3";
  choice.topology = "topology_0";
  choice.merge_type = "wta";
  choice.behaviors = {{"planar_pattern", 1}};
  choice.parameters = {{"walking_speed.SpeedX", 50}};
  a.choice = choice;
  a.similarity = 0.93;
  a.predicted = {{0, 45.2, 3.0, 3.1, "mm/s"}};
  a.candidates = {{"planar_rigid_test3", 0.93, 0.97, 0.96, {{17, 9, 8, 1}, "sim", 53, 0}}};
  a.rejected = {{"fast_low", 0.95, "failure rate 0.40 > 0.20"}};
  a.explain_state = {{1, 0.5, 0.01, 0.002}};
  a.explain_task = {{0, 0.8, 0.0625, 0.05}};
  return a;
}

TEST(QueryJsonTest, EncodesTheAnswerAsTheSpecShowsIt) {
  std::string json = EncodeAnswer(SampleAnswer(), kSchema);
  EXPECT_EQ(json,
            R"({"candidates":[{"configuration":"planar_rigid_test3","evaluation":{"context":)"
            R"({"roughness":0.1,"slope_x":5.0,"slope_y":0.0,"step_hazard":0.04},"failures":0,"n":53,)"
            R"("setup":"sim"},"similarity":0.93,"state_similarity":0.97,"task_similarity":0.96}],)"
            R"("choice":{"behaviors":{"planar_pattern":1.0},"configuration":"planar_rigid_test3",)"
            R"("merge_type":"wta","parameters":{"walking_speed":{"SpeedX":50.0}},"topology":"topology_0"},)"
            R"("explain":{"state":{"slope_x":{"contribution":0.002,"squared_error":0.01,"weight":0.5}},)"
            R"("task":{"velocity_x":{"contribution":0.05,"squared_error":0.0625,"weight":0.8}}},)"
            R"("predicted":{"velocity_x":{"cycle_std":3.1,"mean":45.2,"std":3.0,"unit":"mm/s"}},)"
            R"("rejected":[{"configuration":"fast_low","reason":"failure rate 0.40 > 0.20","similarity":0.95}],)"
            R"("similarity":0.93})");
  // Read back and written again: the same bytes.
  auto back = DecodeAnswer(json, kSchema);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(EncodeAnswer(*back, kSchema), json);
}

TEST(QueryJsonTest, AnswersWithoutChoiceAndAveragedChoicesRoundTrip) {
  Answer none;
  none.reason = "no evaluation matches the requested setups";
  std::string json = EncodeAnswer(none, kSchema);
  EXPECT_NE(json.find(R"("choice":null)"), std::string::npos);
  EXPECT_NE(json.find(R"("reason":"no evaluation matches the requested setups")"), std::string::npos);
  auto back = DecodeAnswer(json, kSchema);
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(back->choice);
  EXPECT_EQ(EncodeAnswer(*back, kSchema), json);

  Answer average = SampleAnswer();
  average.choice->configuration.reset();
  average.choice->behaviors.clear();
  average.choice->merge_type.clear();
  average.choice->derived_from = {{"a", 0.6}, {"b", 0.4}};
  json = EncodeAnswer(average, kSchema);
  EXPECT_NE(json.find(R"("configuration":null)"), std::string::npos);
  EXPECT_NE(json.find(R"("derived_from":[{"configuration":"a","weight":0.6})"), std::string::npos);
  back = DecodeAnswer(json, kSchema);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(EncodeAnswer(*back, kSchema), json);
}

}  // namespace
}  // namespace bblib
