// The runner's experiences: the POST body of SPEC section 5 as the protocol's decoder reads it
// against the reference schema, unique deterministic ids, the --json lines, and the sink.
#include <gtest/gtest.h>

#include <set>

#include "core/schema.h"
#include "protocol/json_codec.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/experience_sink.h"
#include "sim_runner/operator_profile.h"
#include "sim_runner/simulation.h"
#include "tests/testing/temp_dir.h"

namespace bblib::sim {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    out.push_back(text.substr(start, end - start));
  return out;
}

TEST(ExperienceTest, OperatorRunWritesDecodableUniqueExperiences) {
  OdeThreadScope ode;
  testing::TempDir dir;
  const std::string file = dir.File("exp.jsonl");
  Result<Course> course = LoadCourse(*ResolveDataFile("transfer", "courses"));
  ASSERT_TRUE(course.ok());
  std::set<std::string> ids, configurations;
  {
    auto sink = StreamSink::Open(file);
    ASSERT_TRUE(sink.ok());
    for (const std::string op : {"op3", "op4"}) {
      SimulationOptions options;
      options.max_time = 25;
      options.source = "transfer_" + op;
      auto profile = OperatorProfile::Create(op, options.source, 1);
      ASSERT_TRUE(profile.ok());
      Simulation sim(*course, options);
      Result<RunResult> r = sim.Run(**profile, sink->get());
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      EXPECT_GE(r->cycles.size(), 4u);
    }
  }
  const Schema schema = ReferenceHexapodSchema();
  const std::vector<std::string> lines = Lines(testing::ReadFile(file));
  ASSERT_GE(lines.size(), 8u);
  for (const std::string& line : lines) {
    Result<ExperienceBatch> batch = DecodeExperiencesJson(line, schema);
    ASSERT_TRUE(batch.ok()) << batch.status().ToString() << "\n" << line;
    ASSERT_EQ(batch->items.size(), 1u);
    const Experience& e = batch->items[0].experience;
    EXPECT_TRUE(ids.insert(e.experience_id).second) << "duplicate id " << e.experience_id;
    EXPECT_EQ(e.setup, "sim");
    EXPECT_TRUE(e.Validate(schema, true).ok());
    // The inline definition comes with the first use of a configuration only.
    const bool first = configurations.insert(e.configuration).second;
    EXPECT_EQ(batch->items[0].inline_configuration.has_value(), first) << e.configuration;
  }
  EXPECT_TRUE(ids.count("transfer_op3-s1-000000"));
  EXPECT_GT(configurations.size(), 2u) << "the tuner changes parameters every cycle";
}

TEST(ExperienceTest, CycleLineAndSummaryCarrySpecFields) {
  ExperienceRecord r;
  r.experience_id = "x-s1-000001";
  r.configuration = "handcrafted";
  r.source = "x";
  r.t = 3.6;
  r.failure = true;
  r.failure_reason = "stuck";
  const std::string line = CycleLine(r);
  for (const char* field : {"\"state\":", "\"performance\":", "\"outcome\":\"failure\"",
                            "\"configuration\":\"handcrafted\"", "\"t\":3.6",
                            "\"parameters\":{\"posture\":{\"BodyHeight\":0.25"})
    EXPECT_NE(line.find(field), std::string::npos) << field << " in " << line;
  RunSummary s;
  s.failure = "stuck";
  const std::string summary = SummaryLine(s);
  for (const char* field : {"{\"summary\":{\"distance_m\":", "\"time_s\":", "\"completed\":false",
                            "\"failure\":\"stuck\"", "\"cycles\":0", "\"scores\":{"})
    EXPECT_NE(summary.find(field), std::string::npos) << field << " in " << summary;
}

}  // namespace
}  // namespace bblib::sim
