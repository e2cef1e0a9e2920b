// The incremental-shaping hill climber (evolution/shaping.h) on the real ODE robot: a run of a
// few generations with a fixed seed is repeatable, never accepts a worse child, and follows the
// acceptance rule; episodes agree between the graph evaluator and the direct CTRNN.
#include "evolution/shaping.h"

#include <gtest/gtest.h>

#include "evolution/ode_scope.h"

namespace bblib::evolution {
namespace {

ShapingOptions FewGenerations(std::uint64_t seed) {
  ShapingOptions o;
  o.seed = seed;
  o.cpu_budget_seconds = 600;
  o.max_generations = 12;
  o.keep_log = true;
  return o;
}

TEST(ShapingTest, FixedSeedIsRepeatableAndNeverAcceptsAWorseChild) {
  OdeScope ode;
  auto task = MakeTask(2, 0);
  ASSERT_TRUE(task.ok());
  auto first = RunShaping(*task, FewGenerations(42));
  auto second = RunShaping(*task, FewGenerations(42));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(first->generations, 12);
  ASSERT_EQ(first->log.size(), second->log.size());
  int accepted = 0;
  for (std::size_t i = 0; i < first->log.size(); ++i) {
    const auto& a = first->log[i];
    const auto& b = second->log[i];
    EXPECT_EQ(a.child_fitness, b.child_fitness) << "generation " << a.generation;
    EXPECT_EQ(a.parent_fitness, b.parent_fitness);
    EXPECT_EQ(a.accepted, b.accepted);
    if (a.accepted) {
      ++accepted;
      EXPECT_GE(a.child_fitness, a.parent_fitness) << "generation " << a.generation;
    } else {
      EXPECT_TRUE(a.child_fitness < a.parent_fitness ||
                  (first->hardenings > 0 && !a.child_success && !a.child_previous_success));
    }
    // The parent of the next generation is the better of the two (same environment).
    if (i + 1 < first->log.size() && first->log[i + 1].distance == a.distance &&
        first->log[i + 1].steps == a.steps) {
      EXPECT_EQ(first->log[i + 1].parent_fitness, a.accepted ? a.child_fitness : a.parent_fitness);
    }
  }
  EXPECT_GT(accepted, 0) << "some child should be at least as fit in 12 generations";
  EXPECT_EQ(first->best, second->best);
  EXPECT_EQ(first->final_distance, second->final_distance);
  EXPECT_EQ(first->specialization, second->specialization);
  // Another seed is another run.
  auto other = RunShaping(*task, FewGenerations(43));
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(other->best == first->best);
}

TEST(ShapingTest, EpisodeOnTheGraphEqualsTheDirectCtrnn) {
  OdeScope ode;
  auto task = MakeTask(4, 0);
  ASSERT_TRUE(task.ok());
  EXPECT_EQ(task->sensors.size(), 7u);
  std::mt19937_64 rng(3);
  for (int t = 0; t < 3; ++t) {
    CtrnnGenome g = RandomGenome(7, &rng);
    EpisodeOptions options;
    options.steps = 150;
    auto on_graph = RunEpisode(g, *task, options);
    options.use_graph = false;
    auto direct = RunEpisode(g, *task, options);
    ASSERT_TRUE(on_graph.ok() && direct.ok());
    EXPECT_EQ(on_graph->steps, direct->steps);
    EXPECT_NEAR(on_graph->fitness, direct->fitness, 1e-6);
    EXPECT_GE(on_graph->fitness, 0);
    EXPECT_LT(on_graph->fitness, on_graph->grasped ? 3 : 1);
  }
}

TEST(ShapingTest, TasksFollowThePaper) {
  auto r1 = MakeTask(1, 0);
  auto r3 = MakeTask(3, 0);
  auto i = MakeTask(2, 'i');
  ASSERT_TRUE(r1.ok() && r3.ok() && i.ok());
  EXPECT_TRUE(r1->front_raised);
  EXPECT_EQ(r3->start_distance, 2);
  EXPECT_EQ(r1->mutation_rate, 10.0 / 120.0);
  EXPECT_EQ(i->mutation_rate, 10.0 / 288.0);
  EXPECT_EQ(i->sensors.size(), 5u + 8u + 4u + 4u);
  EXPECT_FALSE(MakeTask(5, 0).ok());
  EXPECT_FALSE(MakeTask(2, 'j').ok());
}

}  // namespace
}  // namespace bblib::evolution
