// `bblib-sim auto` against a real server (issue 7): `bblib serve` on 127.0.0.1 with a temporary
// library seeded by two short runs (handcrafted and fast_low on flat), then the autonomous
// traversal of a 2 m course. It completes or fails cleanly, its four scores are within
// 0-100 %, and every cycle it made is recorded on the server (unless --no-record), also when
// the same seed runs again on the grown library.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clients/cpp/client.h"
#include "sim_runner/configuration_file.h"
#include "sim_runner/http_sink.h"
#include "sim_runner/query_weights.h"
#include "sim_runner/simulation.h"
#include "tests/sim_runner/server_process.h"
#include "tests/testing/temp_dir.h"

namespace bblib::sim {
namespace {

using test_server::BinaryPath;
using testing::ServeProcess;

// Records `seconds` of one shipped configuration on flat ground through the HTTP sink.
long Seed(const std::string& url, const std::string& config, double seconds) {
  OdeThreadScope ode;
  Result<NamedGait> gait = LoadConfiguration(config);
  EXPECT_TRUE(gait.ok());
  Result<std::unique_ptr<HttpSink>> sink = HttpSink::Open(url, "");
  EXPECT_TRUE(sink.ok()) << sink.status().ToString();
  SimulationOptions options;
  options.max_time = seconds;
  options.source = "seed_" + config;
  FixedChooser chooser({gait->name, gait->params});
  Simulation sim(*LoadCourse(*ResolveDataFile("flat", "courses")), options);
  Result<RunResult> r = sim.Run(chooser, sink->get());
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return (*sink)->stored();
}

struct Output {
  int code = -1;
  std::vector<nlohmann::json> lines;  // stdout, one JSON object a line
};

Output RunSim(const std::string& args) {
  Output out;
  const std::string command = BinaryPath("bblib-sim") + " " + args + " 2>/dev/null";
  std::FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return out;
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) text.append(buffer, n);
  const int status = pclose(p);
  out.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.lines.push_back(nlohmann::json::parse(line, nullptr, false));
  return out;
}

const char kShortCourse[] =
    "name: short\ndescription: flat ground, a 2 m path\nbounds: {x: [-2, 5], y: [-2, 2]}\n"
    "path: [[0, 0], [2, 0]]\nelements: []\n";

void ExpectScores(const nlohmann::json& summary) {
  for (const char* score : {"position_accuracy", "energy_efficiency", "stability"}) {
    ASSERT_TRUE(summary["scores"][score].is_number()) << score;
    EXPECT_GE(summary["scores"][score].get<double>(), 0) << score;
    EXPECT_LE(summary["scores"][score].get<double>(), 100) << score;
  }
  ASSERT_TRUE(summary["completed"].is_boolean());
  if (!summary["completed"].get<bool>()) {
    EXPECT_TRUE(summary["failure"].is_string()) << "not completed within max-time, or a failure";
  } else {
    EXPECT_TRUE(summary["failure"].is_null());
  }
}

TEST(AutoTest, TraversesAShortCourseWithTheServersChoicesAndRecordsEveryCycle) {
  if (!test_server::ServerBuilt() || !std::filesystem::exists(BinaryPath("bblib-sim")))
    GTEST_SKIP() << "bblib (the server) or bblib-sim is not built in this build directory";
  bblib::testing::TempDir dir;
  ServeProcess server(test_server::ServerOptions(dir.File("lib.db")));
  ASSERT_TRUE(server.running() && server.port() > 0) << "the server did not start";
  EXPECT_GT(Seed(server.url(), "handcrafted", 12), 0);
  EXPECT_GT(Seed(server.url(), "fast_low", 12), 0);
  const std::int64_t before = test_server::ServerExperiences(server.url());
  ASSERT_GT(before, 0);
  const std::string course = dir.File("short.yml");
  bblib::testing::WriteFile(course, kShortCourse);

  const Output run = RunSim("auto --course " + course + " --server " + server.url() +
                            " --json --max-time 90 --seed 3");
  ASSERT_EQ(run.code, 0);
  ASSERT_GE(run.lines.size(), 2u);
  const nlohmann::json summary = run.lines.back()["summary"];
  ASSERT_TRUE(summary.is_object()) << run.lines.back().dump();
  ExpectScores(summary);
  const int cycles = summary["cycles"].get<int>();
  ASSERT_GE(cycles, 1);
  EXPECT_EQ(static_cast<int>(run.lines.size()) - 1, cycles) << "one line per cycle";
  // Every cycle chose a configuration the server holds.
  for (std::size_t i = 0; i + 1 < run.lines.size(); ++i) {
    const std::string name = run.lines[i]["configuration"].get<std::string>();
    EXPECT_TRUE(name == "handcrafted" || name == "fast_low") << name;
  }
  EXPECT_EQ(test_server::ServerExperiences(server.url()), before + cycles)
      << "each cycle recorded once";

  // --no-record with overridden weights: the same traversal, nothing recorded.
  const std::string weights = dir.File("weights.yml");
  bblib::testing::WriteFile(weights, "task: {velocity_x: 1.0, epd: 0.5}\n");
  const Output quiet =
      RunSim("auto --course " + course + " --server " + server.url() +
             " --json --max-time 90 --seed 3 --no-record --task-speed path --weights " + weights);
  ASSERT_EQ(quiet.code, 0);
  ASSERT_FALSE(quiet.lines.empty());
  ExpectScores(quiet.lines.back()["summary"]);
  EXPECT_EQ(test_server::ServerExperiences(server.url()), before + cycles);

  // The same seed again, recorded, on the library that has grown: its ids carry the library's
  // size, so they are new experiences (not conflicts with the first run's ids).
  const Output again = RunSim("auto --course " + course + " --server " + server.url() +
                              " --json --max-time 90 --seed 3");
  ASSERT_EQ(again.code, 0);
  const int cycles_again = again.lines.back()["summary"]["cycles"].get<int>();
  EXPECT_EQ(test_server::ServerExperiences(server.url()), before + cycles + cycles_again);
}

TEST(AutoTest, AWeightsFileNamingAnUnknownFeatureIsRefusedBeforeTheRun) {
  if (!test_server::ServerBuilt() || !std::filesystem::exists(BinaryPath("bblib-sim")))
    GTEST_SKIP() << "bblib or bblib-sim is not built in this build directory";
  bblib::testing::TempDir dir;
  ServeProcess server(test_server::ServerOptions(dir.File("lib.db")));
  ASSERT_TRUE(server.running());
  const std::string weights = dir.File("weights.yml");
  bblib::testing::WriteFile(weights, "task: {velocity_x: 1.0, nope: 0.5}\n");
  const std::string command = BinaryPath("bblib-sim") + " auto --course flat --server " +
                              server.url() + " --weights " + weights + " 2>&1";
  std::FILE* p = popen(command.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string text;
  char buffer[1024];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) text.append(buffer, n);
  const int status = pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 2) << text;
  EXPECT_NE(text.find("nope"), std::string::npos) << text;
  EXPECT_NE(text.find("/task/nope"), std::string::npos) << text;
  EXPECT_EQ(test_server::ServerExperiences(server.url()), 0);
  const std::string bad_speed = BinaryPath("bblib-sim") + " auto --course flat --server " +
                                server.url() + " --task-speed fast 2>&1";
  p = popen(bad_speed.c_str(), "r");
  ASSERT_NE(p, nullptr);
  text.clear();
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;) text.append(buffer, n);
  EXPECT_EQ(WEXITSTATUS(pclose(p)), 2) << text;
  EXPECT_NE(text.find("--task-speed"), std::string::npos) << text;
}

TEST(QueryWeightsTest, TheFileOverridesThePapersWeightsAndBadWeightsNameTheirField) {
  Result<QueryWeights> w = ParseQueryWeights("state: {roughness: 0.5}\ntask: {epd: 0.3}\n", "w");
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_EQ(w->task.at("epd"), 0.3);
  EXPECT_EQ(w->task.at("turn_rate"), 1.0) << "the paper's weight stays";
  EXPECT_EQ(w->task.at("velocity_x"), 0.8);
  EXPECT_EQ(w->task.at("ssm"), 0.0);
  EXPECT_EQ(w->task.at("body_vibration"), 0.1);
  EXPECT_EQ(w->state.at("roughness"), 0.5);
  for (const char* bad : {"task: {epd: -1}\n", "task: {epd: .nan}\n", "task: {epd: [1]}\n"}) {
    Result<QueryWeights> r = ParseQueryWeights(bad, "w.yml");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().ToString().find("/task/epd"), std::string::npos) << r.status().ToString();
  }
  EXPECT_FALSE(ParseQueryWeights("speed: {epd: 1}\n", "w").ok()) << "unknown section";
  EXPECT_FALSE(ParseQueryWeights("[1, 2]\n", "w").ok());
  EXPECT_FALSE(ParseQueryWeights("task: {epd: 1\n", "w").ok()) << "malformed YAML";
}

}  // namespace
}  // namespace bblib::sim
