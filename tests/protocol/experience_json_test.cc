// Experience bodies (single, batch, inline configuration) and the evaluation and report encoders.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <string>

#include "protocol/json_codec.h"
#include "protocol/json_tree.h"
#include "protocol/json_writer.h"
#include "storage/store.h"  // the report structs only (header-only use)

namespace bblib {
namespace {

std::string Field(const Status& status) {
  auto it = status.details().find("field");
  return it == status.details().end() ? "" : it->second;
}

// A complete experience body with one replaceable performance entry.
std::string Body(const std::string& extra_state = "", const std::string& power = "119") {
  return R"({"experience_id": "op3-000123", "configuration": "planar_rigid_test3", "setup": "sim",
    "source": "out_op3", "outcome": "ok",
    "state": {"step_hazard": 0.04, "slope x": {"value": 3.0}, "slope_y": -1.0, "roughness": 0.12)" +
         extra_state + R"(},
    "performance": {"velocity_x": {"mean": 45.2, "std": 3.1}, "velocity_y": 5, "turn_rate": 0,
      "body_height": 250, "body_width": 890, "ssm": 145, "dsa": 20, "epd": {"mean": 0.73},
      "power consumption": )" +
         power + R"(, "body_vibration": 4}})";
}

TEST(ExperienceJsonTest, DecodesPlainNumbersObjectsAndAliases) {
  Schema schema = ReferenceHexapodSchema();
  Result<ExperienceBatch> batch = DecodeExperiencesJson(Body(), schema);
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_FALSE(batch->batch);
  ASSERT_EQ(batch->items.size(), 1u);
  const Experience& e = batch->items[0].experience;
  EXPECT_EQ(e.experience_id, "op3-000123");
  EXPECT_EQ(e.configuration, "planar_rigid_test3");
  EXPECT_EQ(e.setup, "sim");
  EXPECT_EQ(e.source, "out_op3");
  EXPECT_EQ(e.outcome, Outcome::kOk);
  EXPECT_EQ(e.state, (std::vector<double>{0.04, 3.0, -1.0, 0.12}));
  EXPECT_EQ(e.performance[0].mean, 45.2);
  EXPECT_EQ(e.performance[0].std, 3.1);
  EXPECT_EQ(e.performance[1].mean, 5);
  EXPECT_EQ(e.performance[1].std, 0);  // a plain number is {"mean": x, "std": 0}
  EXPECT_EQ(e.performance[7].mean, 0.73);
  EXPECT_TRUE(std::isnan(e.performance[7].std));  // no std given
  EXPECT_EQ(e.performance[8].mean, 119);          // power through its alias
  EXPECT_FALSE(batch->items[0].inline_configuration.has_value());

  // The request form the encoder writes decodes to the same experience.
  Result<ExperienceBatch> again = DecodeExperiencesJson(EncodeExperienceJson(e, schema), schema);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  const Experience& f = again->items[0].experience;
  EXPECT_EQ(f.state, e.state);
  for (std::size_t i = 0; i < e.performance.size(); ++i) {
    EXPECT_EQ(f.performance[i].mean, e.performance[i].mean);
    EXPECT_EQ(std::isnan(f.performance[i].std), std::isnan(e.performance[i].std));
  }
}

TEST(ExperienceJsonTest, EveryFeatureIsRequiredAndUnknownOnesAreRefused) {
  Schema schema = ReferenceHexapodSchema();
  std::string missing = Body();
  missing.replace(missing.find(", \"roughness\": 0.12"), 18, "");
  Status status = DecodeExperiencesJson(missing, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/state/roughness");
  EXPECT_NE(status.message().find("missing state feature"), std::string::npos);

  status = DecodeExperiencesJson(Body(", \"gravity\": 9.81"), schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/state/gravity");
  EXPECT_NE(status.message().find("unknown state feature 'gravity'"), std::string::npos);

  status = DecodeExperiencesJson(Body(", \"slope_x\": 1"), schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_NE(status.message().find("given twice"), std::string::npos);

  std::string no_dsa = Body();
  no_dsa.replace(no_dsa.find("\"dsa\": 20, "), 11, "");
  status = DecodeExperiencesJson(no_dsa, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/performance/dsa");
}

TEST(ExperienceJsonTest, WrongTypesAndNonFiniteValuesAre400) {
  Schema schema = ReferenceHexapodSchema();
  Status status = DecodeExperiencesJson(Body("", "\"119\""), schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/performance/power consumption");

  status = DecodeExperiencesJson(Body("", "1e400"), schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("number overflow"), std::string::npos);
  EXPECT_EQ(Field(status), "/performance/power consumption");  // the parser names where

  status = DecodeExperiencesJson(Body("", "NaN"), schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("malformed JSON"), std::string::npos);

  std::string outcome = Body();
  outcome.replace(outcome.find("\"ok\""), 4, "\"fell\"");
  status = DecodeExperiencesJson(outcome, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(Field(status), "/outcome");

  std::string id = Body();
  id.replace(id.find("\"op3-000123\""), 12, "123");
  status = DecodeExperiencesJson(id, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/experience_id");

  status = DecodeExperiencesJson("[1]", schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "");

  std::string negative_std = Body();
  negative_std.replace(negative_std.find("\"std\": 3.1"), 10, "\"std\": -1");
  status = DecodeExperiencesJson(negative_std, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/performance/velocity_x/std");
}

TEST(ExperienceJsonTest, BatchErrorsCarryIndexAndPointer) {
  Schema schema = ReferenceHexapodSchema();
  std::string good = Body();
  std::string bad = Body(", \"gravity\": 1");
  Result<ExperienceBatch> batch =
      DecodeExperiencesJson("{\"experiences\": [" + good + "," + good + "]}", schema);
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_TRUE(batch->batch);
  EXPECT_EQ(batch->items.size(), 2u);

  Status status =
      DecodeExperiencesJson("{\"experiences\": [" + good + "," + bad + "]}", schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);
  EXPECT_EQ(status.details().at("index"), "1");
  EXPECT_EQ(Field(status), "/experiences/1/state/gravity");

  std::string typed = Body("", "true");
  status = DecodeExperiencesJson("{\"experiences\": [" + typed + "]}", schema).status();
  EXPECT_EQ(status.code(), StatusCode::kUnprocessable);  // a bad element refuses the batch: 422
  EXPECT_EQ(status.details().at("index"), "0");
  EXPECT_EQ(Field(status), "/experiences/0/performance/power consumption");

  status = DecodeExperiencesJson(R"({"experiences": [], "extra": 1})", schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/extra");
}

TEST(ExperienceJsonTest, BatchesOverTheCapAreTooLarge) {
  Schema schema = ReferenceHexapodSchema();
  std::string huge = "{\"experiences\": [";
  for (std::size_t i = 0; i <= kMaxExperienceBatch; ++i) huge += i == 0 ? "0" : ",0";
  huge += "]}";
  Status status = DecodeExperiencesJson(huge, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kTooLarge);
  EXPECT_EQ(Field(status), "/experiences");
}

TEST(ExperienceJsonTest, InlineConfigurationWithDefinitions) {
  Schema schema = ReferenceHexapodSchema();
  std::string body = Body();
  body.replace(body.find("\"planar_rigid_test3\""), 20,
               R"({"name": "new_conf", "merge_type": "wta", "behaviors": {"fresh": 1},
                   "definitions": [{"name": "fresh", "type": "parameter",
                                    "parameters": {"walking_speed": {"SpeedX": 80}}}]})");
  Result<ExperienceBatch> batch = DecodeExperiencesJson(body, schema);
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  const ExperienceBody& item = batch->items[0];
  EXPECT_EQ(item.experience.configuration, "new_conf");
  ASSERT_TRUE(item.inline_configuration.has_value());
  EXPECT_EQ(item.inline_configuration->configuration.name, "new_conf");
  ASSERT_EQ(item.inline_configuration->definitions.size(), 1u);
  EXPECT_EQ(item.inline_configuration->definitions[0].parameters.at("walking_speed.SpeedX"), 80);

  std::string broken = body;
  broken.replace(broken.find("\"SpeedX\": 80"), 12, "\"SpeedX\": null");
  Status status = DecodeExperiencesJson(broken, schema).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Field(status), "/configuration/definitions/0/parameters/walking_speed/SpeedX");
}

TEST(EvaluationJsonTest, EncodesContextCentersAndFeatureStatistics) {
  Schema schema = ReferenceHexapodSchema();
  EvaluationRecord record;
  record.configuration = "planar_rigid_test3";
  record.configuration_hash = "abc";
  record.setup = "sim";
  record.context = Context::Discretize(schema, {0.04, 3.0, -1.0, 0.12});
  record.stats.n = 53;
  record.stats.failures = 1;
  record.stats.features.resize(schema.performance.size());
  record.stats.features[0] = FeatureStats::FromAggregate(53, 45, 3, 0.5);
  std::string text = EncodeEvaluationJson(record, schema);
  // Bin centers min + index * step in decimal: step_hazard bin 17 is 0.04 (in binary,
  // -0.3 + 17 * 0.02 is 0.040000000000000036).
  EXPECT_EQ(record.context.bins[0], 17);
  EXPECT_NE(text.find(R"("context":{"roughness":0.1,"slope_x":5.0,"slope_y":0.0,"step_hazard":)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(R"("step_hazard":0.04})"), std::string::npos) << text;
  EXPECT_EQ(-0.3 + 17 * 0.02, 0.040000000000000036);
  EXPECT_NE(
      text.find(R"("velocity_x":{"cycle_std":0.5,"mean":45.0,"n":53,"std":3.0,"unit":"mm/s"})"),
      std::string::npos)
      << text;
  EXPECT_EQ(text.find("velocity_y"), std::string::npos);  // empty features are left out
  EXPECT_NE(text.find(R"("failures":1)"), std::string::npos);
  EXPECT_NE(text.find(R"("n":53)"), std::string::npos);

  struct Report {
    std::int64_t stored = 1;
    std::int64_t duplicates = 2;
    std::vector<EvaluationRecord> evaluations;
  } report;
  report.evaluations.push_back(record);
  std::string encoded = EncodeRecordReport(report, schema);
  EXPECT_EQ(
      encoded.rfind(R"({"duplicates":2,"evaluations":[{"configuration":"planar_rigid_test3")", 0),
      0u)
      << encoded;
  EXPECT_NE(encoded.find(R"("stored":1})"), std::string::npos);

  Counts counts;
  counts.behaviors = 3;
  counts.failures = 7;
  EXPECT_EQ(EncodeCountsJson(counts),
            R"({"aggregates":0,"behaviors":3,"configurations":0,"contexts":0,"evaluations":0,)"
            R"("experiences":0,"failures":7})");
}

TEST(ReportJsonTest, EncodesTheStoresReports) {
  Schema schema = ReferenceHexapodSchema();
  ApplyReport apply;
  apply.behaviors_added = 3;
  apply.aggregates_added = 1;
  apply.duplicates = 2;
  apply.renames = {"hexapod: behavior a -> a~1234abcd"};
  EXPECT_EQ(EncodeApplyReport(apply, schema),
            R"({"aggregates_added":1,"behaviors_added":3,"configurations_added":0,)"
            R"("contexts_added":0,"duplicates":2,"evaluations":[],"evaluations_added":0,)"
            R"("experiences_added":0,"renames":["hexapod: behavior a -> a~1234abcd"]})");
  ForgetReport forget;
  forget.experiences_removed = 5;
  forget.evaluations_removed = 1;
  EXPECT_EQ(EncodeForgetReport(forget, schema),
            R"({"aggregates_removed":0,"evaluations":[],"evaluations_recomputed":0,)"
            R"("evaluations_removed":1,"experiences_removed":5})");
  RecordReport record;
  record.stored = 4;
  EXPECT_EQ(EncodeRecordReport(record, schema), R"({"duplicates":0,"evaluations":[],"stored":4})");
}

// The record report as session 7's encoder wrote it, with protocol::JsonWriter (kept here as
// the reference of the direct encoder that replaced it).
std::string ReferenceRecordReport(std::int64_t stored, std::int64_t duplicates,
                                  const std::vector<EvaluationRecord>& evaluations,
                                  const Schema& schema) {
  auto by_name = [](const auto& features) {
    std::vector<std::size_t> order(features.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return features[a].name < features[b].name; });
    return order;
  };
  const auto state_order = by_name(schema.state);
  const auto performance_order = by_name(schema.performance);
  protocol::JsonWriter out;
  out.BeginObject().Key("duplicates").Int(duplicates).Key("evaluations").BeginArray();
  for (const auto& record : evaluations) {
    out.BeginObject();
    out.Key("configuration").String(record.configuration);
    out.Key("configuration_hash").String(record.configuration_hash);
    out.Key("context").BeginObject();
    for (std::size_t i : state_order) {
      if (record.context.Has(i)) out.Key(schema.state[i].name).Value(record.context.Value(schema, i));
    }
    out.EndObject();
    out.Key("failures").Int(record.stats.failures);
    out.Key("n").Int(record.stats.n);
    out.Key("performance").BeginObject();
    for (std::size_t i : performance_order) {
      if (i >= record.stats.features.size()) continue;
      const FeatureStats& f = record.stats.features[i];
      if (f.empty()) continue;
      out.Key(schema.performance[i].name).BeginObject();
      if (f.cycle_count > 0) out.Key("cycle_std").Value(f.cycle_mean);
      out.Key("mean").Value(f.mean).Key("n").Int(f.count).Key("std").Value(f.Std());
      out.Key("unit").String(schema.performance[i].unit);
      out.EndObject();
    }
    out.EndObject();
    out.Key("setup").String(record.setup);
    out.EndObject();
  }
  out.EndArray().Key("stored").Int(stored).EndObject();
  return out.Take();
}

// The ingest answer's direct encoder writes exactly what session 7's JsonWriter encoder did, and
// the same JSON as the tree encoder (nlohmann-json; it may spell a number with more digits,
// which reads back as the same double): random evaluations (missing context values, empty
// features, with and without cycle stds, names and strings that need escaping), and two
// schemas in turn on the same thread (its cached key text must follow the names and units).
TEST(ReportJsonTest, RecordReportEqualsTheTreeEncoder) {
  Schema reference = ReferenceHexapodSchema();
  Schema other = reference;
  other.state[1].name = "slope\"x";
  other.performance[2].name = "a_first";
  other.performance[3].unit = "m/s\\";
  std::mt19937_64 random(8);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(random);
  };
  for (int round = 0; round < 200; ++round) {
    const Schema& schema = round % 3 == 2 ? other : reference;
    std::vector<EvaluationRecord> records(static_cast<std::size_t>(round % 4));
    for (auto& record : records) {
      record.configuration = round % 5 == 0 ? "c\n\"q\"" : "planar_" + std::to_string(round);
      record.configuration_hash = std::string(64, 'a' + static_cast<char>(round % 6));
      record.setup = round % 2 ? "sim" : "real:\u00e9";
      std::vector<double> state;
      for (const auto& f : schema.state) {
        state.push_back(uniform(0, 1) < 0.2 ? kAbsent : uniform(f.min, f.max));
      }
      record.context = Context::Discretize(schema, state);
      record.stats.n = static_cast<std::int64_t>(random() % 1000) + 1;
      record.stats.failures = record.stats.n / 3;
      record.stats.features.resize(schema.performance.size());
      for (auto& f : record.stats.features) {
        const double pick = uniform(0, 1);
        if (pick < 0.2) continue;  // empty: left out
        f = FeatureStats::FromAggregate(static_cast<std::int64_t>(random() % 50) + 1,
                                        uniform(-200, 200), uniform(0, 5),
                                        pick < 0.6 ? uniform(0, 2) : 0);
        if (pick >= 0.6) f.cycle_count = 0;
      }
    }
    const std::int64_t stored = round, duplicates = round % 7;
    const std::string direct = EncodeRecordReportJson(stored, duplicates, records, schema);
    ASSERT_EQ(direct, ReferenceRecordReport(stored, duplicates, records, schema)) << round;
    const std::string tree = "{\"duplicates\":" + std::to_string(duplicates) +
                             ",\"evaluations\":" + EncodeEvaluationsJson(records, schema) +
                             ",\"stored\":" + std::to_string(stored) + "}";
    auto direct_tree = protocol::ParseJson(direct), reference_tree = protocol::ParseJson(tree);
    ASSERT_TRUE(direct_tree.ok() && reference_tree.ok()) << round;
    ASSERT_EQ(*direct_tree, *reference_tree) << round;
  }
}

}  // namespace
}  // namespace bblib
