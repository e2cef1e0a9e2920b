// Storing an evolved controller through a real in-process server (evolution/library_writer.h):
// the case base is created when missing, the graph behavior runs to the same motor commands as
// the genome it was built from, the genome reads back, and the evaluation carries the metrics;
// all of it survives a server restart on the same library file.
#include "evolution/library_writer.h"

#include <gtest/gtest.h>

#include "evolution/ode_scope.h"
#include "graph/evaluator.h"
#include "tests/server/server_fixture.h"

namespace bblib::evolution {
namespace {

std::unique_ptr<client::Client> Connect(const testing::TestServer& server) {
  client::ClientOptions options;
  options.url = "http://127.0.0.1:" + std::to_string(server.port());
  auto created = client::Client::Create(options);
  EXPECT_TRUE(created.ok()) << created.status().ToString();
  return std::move(created).value();
}

TEST(LibraryWriterTest, StoresGraphGenomeConfigurationAndEvaluation) {
  OdeScope ode;
  auto task = MakeTask(4, 0);
  ASSERT_TRUE(task.ok());
  ShapingOptions options;
  options.seed = 9;
  options.max_generations = 3;
  auto run = RunShaping(*task, options);
  ASSERT_TRUE(run.ok()) << run.status().ToString();

  testing::TempDir dir;  // outlives both servers
  const std::string db = dir.File("lib.db");
  std::string name;
  {
    testing::TestServer server({}, {}, db);
    auto client = Connect(server);
    EXPECT_EQ(client->GetCaseBase(kEvolutionCaseBase).status().code(), StatusCode::kNotFound);
    ASSERT_TRUE(EnsureEvolutionCaseBase(client.get()).ok());
    ASSERT_TRUE(EnsureEvolutionCaseBase(client.get()).ok()) << "a second call finds it";
    auto stored = StoreRun(client.get(), *task, 9, *run);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    name = stored->configuration;
    EXPECT_EQ(name.rfind("ctrnn_r4_s9_", 0), 0u) << name;
    // Storing the same run again is a retry: same names, same content, no error.
    ASSERT_TRUE(StoreRun(client.get(), *task, 9, *run).ok());
    server.Shutdown();
  }
  // The library file as a new server sees it.
  testing::TestServer server({}, {}, db);
  auto client = Connect(server);
  auto schema = client->GetCaseBase(kEvolutionCaseBase);
  ASSERT_TRUE(schema.ok());
  EXPECT_EQ(*schema, EvolutionSchema());
  auto graph = client->GetBehavior(kEvolutionCaseBase, name);
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  ASSERT_EQ(graph->kind, BehaviorKind::kGraph);
  EXPECT_EQ(graph->graph, BuildCtrnnGraph(run->best, task->SensorNames(), task->step));
  auto genome = client->GetBehavior(kEvolutionCaseBase, name + ".genome");
  ASSERT_TRUE(genome.ok());
  auto decoded = GenomeFromParameters(genome->parameters, task->SensorNames());
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(*decoded, run->best);
  // The stored graph, run on the evaluator, gives the direct CTRNN's commands.
  auto evaluator = GraphEvaluator::Create(graph->graph);
  ASSERT_TRUE(evaluator.ok());
  DirectCtrnn direct(*decoded, task->step);
  NamedValues inputs;
  std::vector<double> s(task->sensors.size(), 0.5);
  for (const auto& n : task->SensorNames()) inputs[n] = 0.5;
  for (int k = 0; k < 5; ++k) {
    auto out = evaluator->Step(inputs);
    ASSERT_TRUE(out.ok());
    auto motors = direct.Step(s);
    for (int i = 0; i < kNeurons; ++i) EXPECT_NEAR(out->at("motor" + std::to_string(i)), motors[i], 1e-9);
  }
  client::EvaluationFilter filter;
  filter.setup = kEvolutionSetup;
  auto page = client->ListEvaluations(kEvolutionCaseBase, *schema, filter);
  ASSERT_TRUE(page.ok()) << page.status().ToString();
  ASSERT_EQ(page->evaluations.size(), 1u);
  const EvaluationRecord& e = page->evaluations.front();
  EXPECT_EQ(e.configuration, name);
  EXPECT_EQ(e.setup, kEvolutionSetup);
  EXPECT_EQ(e.stats.n, 1) << "the retry was a duplicate";
  const int rate = schema->FindPerformance("adaptation_rate");
  const int spec = schema->FindPerformance("specialization");
  ASSERT_GE(rate, 0);
  ASSERT_GE(spec, 0);
  EXPECT_DOUBLE_EQ(e.stats.features[static_cast<std::size_t>(rate)].mean, run->final_distance);
  EXPECT_DOUBLE_EQ(e.stats.features[static_cast<std::size_t>(spec)].mean, run->specialization);
}

}  // namespace
}  // namespace bblib::evolution
