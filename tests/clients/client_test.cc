// The C++ client against a real in-process server: every call, its answer compared with what
// the service itself holds, and the error paths of the writes (409, 422 with details, 404).
#include "clients/cpp/client.h"

#include <gtest/gtest.h>

#include "protocol/query_json.h"
#include "tests/clients/client_helpers.h"

namespace bblib {
namespace {

using testing::Connect;
using testing::Detail;
using testing::MakeExperience;
using testing::TestServer;

#define ASSERT_OK(expr)                                          \
  do {                                                           \
    const auto& ok_ = (expr);                                    \
    ASSERT_TRUE(ok_.ok()) << ok_.status().ToString();            \
  } while (0)

void ExpectSameEvaluation(const EvaluationRecord& got, const EvaluationRecord& want) {
  EXPECT_EQ(got.configuration, want.configuration);
  EXPECT_EQ(got.configuration_hash, want.configuration_hash);
  EXPECT_EQ(got.setup, want.setup);
  EXPECT_EQ(got.context, want.context);
  EXPECT_EQ(got.stats.n, want.stats.n);
  EXPECT_EQ(got.stats.failures, want.stats.failures);
  ASSERT_EQ(got.stats.features.size(), want.stats.features.size());
  for (std::size_t i = 0; i < got.stats.features.size(); ++i) {
    EXPECT_EQ(got.stats.features[i].count, want.stats.features[i].count) << i;
    EXPECT_EQ(got.stats.features[i].mean, want.stats.features[i].mean) << i;
    EXPECT_NEAR(got.stats.features[i].Std(), want.stats.features[i].Std(), 1e-9) << i;
  }
}

TEST(ClientTest, HealthAndCaseBasesMatchTheService) {
  TestServer server;
  auto c = Connect(server);
  testing::Seed(*c);
  auto health = c->GetHealth();
  ASSERT_OK(health);
  auto direct = server.service().GetHealth();
  EXPECT_EQ(health->uuid, direct->uuid);
  EXPECT_EQ(health->schema_version, direct->schema_version);
  ASSERT_EQ(health->casebases.size(), 1u);
  EXPECT_EQ(health->casebases[0].name, "hexapod");
  EXPECT_EQ(health->casebases[0].counts.behaviors, 1);
  EXPECT_EQ(health->casebases[0].counts.configurations, 1);
  auto list = c->ListCaseBases();
  ASSERT_OK(list);
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].counts.configurations, 1);
  auto schema = c->GetCaseBase("hexapod");
  ASSERT_OK(schema);
  EXPECT_EQ(*schema, *server.service().GetCaseBase("hexapod"));
  auto missing = c->GetCaseBase("nope");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(Detail(missing.status(), "http_status"), "404");
  EXPECT_EQ(Detail(missing.status(), "error"), "not_found");
}

TEST(ClientTest, CreateCaseBaseAndItsErrors) {
  TestServer server;
  auto c = Connect(server);
  auto quad = DecodeSchemaJson(R"({"name": "quad",
    "state_features": [{"name": "slope", "unit": "deg", "min": -30, "max": 30, "step": 5}],
    "performance_features": [{"name": "speed", "unit": "m/s", "min": 0, "max": 2,
                              "kind": "action"}]})");
  ASSERT_OK(quad);
  ASSERT_TRUE(c->CreateCaseBase(*quad).ok());
  EXPECT_EQ(*c->GetCaseBase("quad"), *quad);
  Schema other = *quad;
  other.state[0].step = 10;
  Status taken = c->CreateCaseBase(other);
  EXPECT_EQ(taken.code(), StatusCode::kConflict) << taken.ToString();
  Schema bad = *quad;
  bad.name = "bad";
  bad.state[0].max = -40;  // below min
  Status refused = c->CreateCaseBase(bad);
  EXPECT_EQ(refused.code(), StatusCode::kUnprocessable) << refused.ToString();
  EXPECT_FALSE(Detail(refused, "field").empty()) << refused.ToString();
  EXPECT_EQ(server.service().ListCaseBases()->size(), 2u);
}

TEST(ClientTest, BehaviorsAndConfigurations) {
  TestServer server;
  auto c = Connect(server);
  Behavior pattern = testing::PatternBehavior();
  auto put = c->PutBehavior("hexapod", pattern);
  ASSERT_OK(put);
  EXPECT_TRUE(put->created);
  EXPECT_EQ(put->hash, pattern.Hash());
  EXPECT_FALSE(c->PutBehavior("hexapod", pattern)->created);
  Behavior changed = pattern;
  changed.parameters["walking_speed.SpeedX"] = 60;
  auto conflict = c->PutBehavior("hexapod", changed);
  EXPECT_EQ(conflict.status().code(), StatusCode::kConflict) << conflict.status().ToString();
  auto read = c->GetBehavior("hexapod", "pattern");
  ASSERT_OK(read);
  EXPECT_EQ(read->Hash(), pattern.Hash());
  EXPECT_EQ(c->ListBehaviors("hexapod")->size(), 1u);
  EXPECT_EQ(c->GetBehavior("hexapod", "nope").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(c->PutBehavior("nope", pattern).status().code(), StatusCode::kNotFound);

  ConfigurationSpec walk = testing::WalkConfiguration();
  auto put_walk = c->PutConfiguration("hexapod", walk);
  ASSERT_OK(put_walk);
  EXPECT_TRUE(put_walk->created);
  auto walk_read = c->GetConfiguration("hexapod", "walk");
  ASSERT_OK(walk_read);
  EXPECT_EQ(walk_read->behaviors, walk.behaviors);
  EXPECT_EQ(walk_read->merge_type, walk.merge_type);
  auto listed = c->ListConfigurations("hexapod");
  ASSERT_OK(listed);
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].name, "walk");
  ConfigurationSpec unknown = walk;
  unknown.name = "ghost";
  unknown.behaviors = {{"no_such_behavior", 1.0}};
  auto refused = c->PutConfiguration("hexapod", unknown);
  EXPECT_EQ(refused.status().code(), StatusCode::kUnprocessable) << refused.status().ToString();
  EXPECT_EQ(c->GetConfiguration("hexapod", "ghost").status().code(), StatusCode::kNotFound);
}

TEST(ClientTest, RecordExperiencesReportsEvaluationsDuplicatesAndConflicts) {
  TestServer server;
  auto c = Connect(server);
  testing::Seed(*c);
  Schema schema = *c->GetCaseBase("hexapod");
  std::vector<Experience> batch = {MakeExperience(schema, "e1", 40),
                                   MakeExperience(schema, "e2", 41),
                                   MakeExperience(schema, "e3", 42)};
  auto stored = c->RecordExperiences("hexapod", schema, batch);
  ASSERT_OK(stored);
  EXPECT_EQ(stored->stored, 3);
  EXPECT_EQ(stored->duplicates, 0);
  ASSERT_EQ(stored->evaluations.size(), 1u);
  auto direct = server.service().ListEvaluations("hexapod", {});
  ASSERT_EQ(direct->size(), 1u);
  ExpectSameEvaluation(stored->evaluations[0], (*direct)[0]);
  EXPECT_EQ(stored->evaluations[0].stats.n, 3);

  // A retry of the same batch is recognized, not counted again.
  auto again = c->RecordExperiences("hexapod", schema, batch);
  ASSERT_OK(again);
  EXPECT_EQ(again->stored, 0);
  EXPECT_EQ(again->duplicates, 3);

  // A known experience_id with other content: 409, nothing stored.
  auto conflict = c->RecordExperiences("hexapod", schema, {MakeExperience(schema, "e1", 99)});
  EXPECT_EQ(conflict.status().code(), StatusCode::kConflict) << conflict.status().ToString();
  EXPECT_EQ(Detail(conflict.status(), "http_status"), "409");
  EXPECT_FALSE(conflict.status().message().empty());

  // A batch with one incomplete experience: 422 naming its index and field, nothing stored.
  Experience incomplete = MakeExperience(schema, "e5", 44);
  incomplete.performance[0].mean = kAbsent;  // the encoder leaves the feature out
  auto refused = c->RecordExperiences("hexapod", schema,
                                      {MakeExperience(schema, "e4", 43), incomplete});
  EXPECT_EQ(refused.status().code(), StatusCode::kUnprocessable) << refused.status().ToString();
  EXPECT_EQ(Detail(refused.status(), "index"), "1") << refused.status().ToString();
  EXPECT_EQ(Detail(refused.status(), "field").rfind("/experiences/1", 0), 0u)
      << refused.status().ToString();
  EXPECT_EQ(server.service().Count("hexapod")->experiences, 3);

  // An empty batch sends nothing.
  auto empty = c->RecordExperiences("hexapod", schema, {});
  ASSERT_OK(empty);
  EXPECT_EQ(empty->stored, 0);
}

TEST(ClientTest, InlineConfigurationsAndRawBodies) {
  TestServer server;
  auto c = Connect(server);
  Schema schema = *c->GetCaseBase("hexapod");
  client::ConfigurationDefinition definition;
  definition.configuration = testing::WalkConfiguration();
  definition.configuration.name = "inline_walk";
  definition.behaviors = {testing::PatternBehavior()};
  auto stored = c->RecordExperiences(
      "hexapod", schema,
      {MakeExperience(schema, "i1", 45, "inline_walk"), MakeExperience(schema, "i2", 46, "inline_walk")},
      {definition});
  ASSERT_OK(stored);
  EXPECT_EQ(stored->stored, 2);
  ASSERT_OK(c->GetConfiguration("hexapod", "inline_walk"));
  ASSERT_OK(c->GetBehavior("hexapod", "pattern"));

  // A body encoded elsewhere (the simulation runner's), one experience without a batch.
  auto raw = c->RecordExperiencesJson("hexapod", schema,
                                      testing::ExperienceJson("j1", 47, "inline_walk"));
  ASSERT_OK(raw);
  EXPECT_EQ(raw->stored, 1);
  ASSERT_EQ(raw->evaluations.size(), 1u);
  EXPECT_EQ(raw->evaluations[0].stats.n, 3);
}

TEST(ClientTest, QueryGivesTheServiceAnswer) {
  TestServer server;
  auto c = Connect(server);
  testing::Seed(*c);
  Schema schema = *c->GetCaseBase("hexapod");
  ASSERT_OK(c->RecordExperiences("hexapod", schema,
                                 {MakeExperience(schema, "q1", 45), MakeExperience(schema, "q2", 47)}));
  auto request = DecodeQuery(
      R"({"state": {"step_hazard": 0.04, "slope_x": 5, "slope_y": 0, "roughness": 0.1},
          "task": {"velocity_x": {"value": 45, "weight": 1}}})",
      schema);
  ASSERT_OK(request);
  auto answer = c->Query("hexapod", schema, *request);
  ASSERT_OK(answer);
  ASSERT_TRUE(answer->choice.has_value());
  EXPECT_EQ(answer->choice->configuration, "walk");
  auto direct = server.service().Query("hexapod", *request);
  ASSERT_OK(direct);
  EXPECT_EQ(EncodeAnswer(*answer, schema), EncodeAnswer(*direct, schema));
  EXPECT_EQ(c->Query("nope", schema, *request).status().code(), StatusCode::kNotFound);
}

TEST(ClientTest, ListEvaluationsPagesAndFilters) {
  TestServer server;
  auto c = Connect(server);
  testing::Seed(*c);
  Schema schema = *c->GetCaseBase("hexapod");
  ASSERT_OK(c->RecordExperiences("hexapod", schema,
                                 {MakeExperience(schema, "p1", 45, "walk", "op1", 3),
                                  MakeExperience(schema, "p2", 45, "walk", "op1", 10),
                                  MakeExperience(schema, "p3", 45, "walk", "op1", 20)}));
  auto direct = *server.service().ListEvaluations("hexapod", {});
  ASSERT_EQ(direct.size(), 3u);
  client::EvaluationFilter filter;
  filter.limit = 2;
  auto first = c->ListEvaluations("hexapod", schema, filter);
  ASSERT_OK(first);
  ASSERT_EQ(first->evaluations.size(), 2u);
  EXPECT_EQ(first->next_offset, 2);
  filter.offset = first->next_offset;
  auto second = c->ListEvaluations("hexapod", schema, filter);
  ASSERT_OK(second);
  ASSERT_EQ(second->evaluations.size(), 1u);
  EXPECT_EQ(second->next_offset, -1);
  ExpectSameEvaluation(first->evaluations[0], direct[0]);
  ExpectSameEvaluation(first->evaluations[1], direct[1]);
  ExpectSameEvaluation(second->evaluations[0], direct[2]);
  client::EvaluationFilter real;
  real.setup = "real";
  EXPECT_TRUE(c->ListEvaluations("hexapod", schema, real)->evaluations.empty());
  client::EvaluationFilter by_name;
  by_name.configuration = "walk";
  by_name.setup = "sim";
  EXPECT_EQ(c->ListEvaluations("hexapod", schema, by_name)->evaluations.size(), 3u);
  client::EvaluationFilter too_many;
  too_many.limit = 20000;
  auto refused = c->ListEvaluations("hexapod", schema, too_many);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Detail(refused.status(), "field"), "limit");
}

TEST(ClientTest, StatsForgetExportAndImport) {
  TestServer server;
  auto c = Connect(server);
  testing::Seed(*c);
  Schema schema = *c->GetCaseBase("hexapod");
  ASSERT_OK(c->RecordExperiences("hexapod", schema,
                                 {MakeExperience(schema, "f1", 45, "walk", "op1"),
                                  MakeExperience(schema, "f2", 46, "walk", "op1"),
                                  MakeExperience(schema, "f3", 47, "walk", "op2")}));
  auto raw = server.Client();
  auto stats = c->Stats("hexapod", "sim");
  ASSERT_OK(stats);
  EXPECT_EQ(*stats, raw.Get("/v1/casebases/hexapod/stats?setup=sim")->body);
  EXPECT_EQ(c->Stats("nope").status().code(), StatusCode::kNotFound);

  auto exported = c->Export("hexapod");
  ASSERT_OK(exported);
  EXPECT_EQ(*exported, raw.Get("/v1/casebases/hexapod/export?format=json")->body);
  auto yaml = c->Export("hexapod", client::ExportFormat::kYaml);
  ASSERT_OK(yaml);
  EXPECT_EQ(*yaml, raw.Get("/v1/casebases/hexapod/export?format=yaml")->body);

  auto forgotten = c->Forget("hexapod", schema, "op1");
  ASSERT_OK(forgotten);
  EXPECT_EQ(forgotten->experiences_removed, 2);
  EXPECT_EQ(forgotten->evaluations_recomputed, 1);
  ASSERT_EQ(forgotten->evaluations.size(), 1u);
  EXPECT_EQ(forgotten->evaluations[0].stats.n, 1);
  EXPECT_EQ(server.service().Count("hexapod")->experiences, 1);
  auto no_source = c->Forget("hexapod", schema, "");
  EXPECT_EQ(no_source.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Detail(no_source.status(), "field"), "source");

  // The exported document (before the forget) into a second library, in both formats.
  for (const std::string* document : {&*exported, &*yaml}) {
    TestServer other;
    auto d = Connect(other);
    auto imported = d->Import("hexapod", *document);
    ASSERT_OK(imported);
    EXPECT_EQ(imported->experiences_added, 3);
    EXPECT_EQ(imported->behaviors_added, 1);
    EXPECT_EQ(imported->configurations_added, 1);
    ASSERT_EQ(imported->evaluations.size(), 1u);
    EXPECT_EQ(imported->evaluations[0].stats.n, 3);
    auto repeated = d->Import("hexapod", *document);
    ASSERT_OK(repeated);
    EXPECT_EQ(repeated->experiences_added, 0);
    EXPECT_EQ(repeated->duplicates, 3);
    EXPECT_EQ(other.service().Count("hexapod")->experiences, 3);
    auto wrong_route = d->Import("quad", *document);
    EXPECT_EQ(wrong_route.status().code(), StatusCode::kUnprocessable);
    EXPECT_EQ(Detail(wrong_route.status(), "field"), "/casebases");
  }
}

}  // namespace
}  // namespace bblib
