// `bblib-sim optimize` end to end (issue 7): against a real server whose library holds an
// evaluation of the handcrafted pattern on flat ground, a short CMA-ES run (2 generations of 6,
// 15 s per candidate) at 50 mm/s for epd stores its best as a new parameter behavior with its
// evaluation (setup sim); a query for walking at 50 mm/s on flat ground as efficiently as
// possible then picks it over the handcrafted pattern.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "clients/cpp/client.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/http_sink.h"
#include "sim_runner/simulation.h"
#include "tests/sim_runner/server_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib::sim {
namespace {

using test_server::BinaryPath;
using testing::ServeProcess;

std::string Capture(const std::string& command, int* code) {
  std::FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return "";
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) text.append(buffer, n);
  const int status = pclose(p);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return text;
}

TEST(OptimizeTest, TheStoredOptimumIsWhatAQueryForEfficientWalkingAt50MmPerSecondPicks) {
  if (!test_server::ServerBuilt() || !std::filesystem::exists(BinaryPath("bblib-sim")))
    GTEST_SKIP() << "bblib (the server) or bblib-sim is not built in this build directory";
  bblib::testing::TempDir dir;
  ServeProcess server(test_server::ServerOptions(dir.File("lib.db")));
  ASSERT_TRUE(server.running());
  {  // The handcrafted pattern's evaluation on flat ground, as a library would hold it.
    OdeThreadScope ode;
    Result<NamedGait> gait = LoadConfiguration("handcrafted");
    ASSERT_TRUE(gait.ok());
    Result<std::unique_ptr<HttpSink>> sink = HttpSink::Open(server.url(), "");
    ASSERT_TRUE(sink.ok()) << sink.status().ToString();
    SimulationOptions options;
    options.max_time = 15;
    options.source = "seed_handcrafted";
    FixedChooser chooser({gait->name, gait->params});
    Simulation sim(*LoadCourse(*ResolveDataFile("flat", "courses")), options);
    ASSERT_TRUE(sim.Run(chooser, sink->get()).ok());
  }
  const std::int64_t before = test_server::ServerExperiences(server.url());
  ASSERT_GT(before, 0);

  int code = -1;
  const std::string text = Capture(BinaryPath("bblib-sim") +
                                       " optimize --course flat --speed 50 --objective epd "
                                       "--generations 2 --lambda 6 --eval-seconds 15 --threads 2 "
                                       "--seed 1 --quiet --json --server " +
                                       server.url(),
                                   &code);
  ASSERT_EQ(code, 0) << text;
  const nlohmann::json out = nlohmann::json::parse(text, nullptr, false)["optimize"];
  ASSERT_TRUE(out.is_object()) << text;
  const std::string name = out["name"].get<std::string>();
  EXPECT_EQ(out["generations"].get<int>(), 2);
  EXPECT_EQ(out["evaluations"].get<int>(), 13) << "the start and 2 x 6 candidates";
  const double start_epd = out["start"]["objective"].get<double>();
  const double best_epd = out["best"]["objective"].get<double>();
  EXPECT_LT(best_epd, start_epd) << "CMA-ES improved on the handcrafted pattern";
  EXPECT_EQ(out["best"]["parameters"]["walking_speed"]["SpeedX"].get<double>(), 50);
  const int stored = out["stored_experiences"].get<int>();
  ASSERT_GE(stored, 1);
  EXPECT_EQ(test_server::ServerExperiences(server.url()), before + stored);

  client::ClientOptions options;
  options.url = server.url();
  auto c = client::Client::Create(options);
  ASSERT_TRUE(c.ok());
  // The new parameter behavior holds the printed parameters.
  Result<Behavior> behavior = (*c)->GetBehavior("hexapod", name);
  ASSERT_TRUE(behavior.ok()) << behavior.status().ToString();
  EXPECT_EQ(behavior->kind, BehaviorKind::kParameter);
  EXPECT_EQ(behavior->parameters.at("posture.BodyHeight"),
            out["best"]["parameters"]["posture"]["BodyHeight"].get<double>());
  EXPECT_EQ(behavior->parameters.at("walking_speed.ShiftTime"),
            out["best"]["parameters"]["walking_speed"]["ShiftTime"].get<double>());
  // Its evaluation, setup sim, n = the stored experiences.
  Result<Schema> schema = (*c)->GetCaseBase("hexapod");
  ASSERT_TRUE(schema.ok());
  client::EvaluationFilter filter;
  filter.configuration = name;
  auto page = (*c)->ListEvaluations("hexapod", *schema, filter);
  ASSERT_TRUE(page.ok()) << page.status().ToString();
  std::int64_t n = 0;
  for (const auto& e : page->evaluations) {
    EXPECT_EQ(e.setup, "sim");
    n += e.stats.n;
  }
  EXPECT_EQ(n, stored);

  // Walking at 50 mm/s on flat ground, as efficiently as possible.
  QueryRequest q;
  for (const char* f : {"step_hazard", "slope_x", "slope_y", "roughness"})
    q.state.push_back({static_cast<std::size_t>(schema->FindState(f)), 0.0, 1.0});
  q.task.push_back({static_cast<std::size_t>(schema->FindPerformance("velocity_x")), 50.0, 1.0});
  q.task.push_back({static_cast<std::size_t>(schema->FindPerformance("turn_rate")), 0.0, 1.0});
  q.task.push_back({static_cast<std::size_t>(schema->FindPerformance("epd")), std::nullopt, 1.0});
  q.setups = {"sim"};
  Result<Answer> answer = (*c)->Query("hexapod", *schema, q);
  ASSERT_TRUE(answer.ok()) << answer.status().ToString();
  ASSERT_TRUE(answer->choice.has_value()) << answer->reason;
  EXPECT_EQ(answer->choice->configuration.value_or(""), name);
  ASSERT_GE(answer->candidates.size(), 2u) << "the handcrafted pattern competed";
}

}  // namespace
}  // namespace bblib::sim
