// Failure detection on staged scenes (issue 5): each failure of SPEC section 8 ends the run
// before max-time, is the summary's failure, and is carried by the last cycle's experience
// (outcome failure) with the place it happened. The stuck failure is tested in physics_test.cc
// (a 100 mm swing at the 12 cm riser).
#include <gtest/gtest.h>

#include "sim_runner/configuration_file.h"
#include "sim_runner/simulation.h"

namespace bblib::sim {
namespace {

Decision Named(const std::string& config) {
  Result<NamedGait> g = LoadConfiguration(config);
  EXPECT_TRUE(g.ok()) << g.status().ToString();
  return {g->name, g->params};
}

RunResult RunScene(const std::string& yaml, const Decision& d, double seconds) {
  Result<Course> course = ParseCourse(yaml, "scene.yml");
  EXPECT_TRUE(course.ok()) << course.status().ToString();
  OdeThreadScope ode;
  SimulationOptions options;
  options.max_time = seconds;
  options.source = "scene";
  FixedChooser chooser(d);
  Simulation sim(*course, options);
  Result<RunResult> r = sim.Run(chooser, nullptr);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

void ExpectFailure(const RunResult& run, const std::string& failure, double max_time) {
  EXPECT_FALSE(run.summary.completed);
  EXPECT_EQ(run.summary.failure, failure);
  EXPECT_LT(run.summary.time_s, max_time) << "the failure ends the run";
  ASSERT_FALSE(run.cycles.empty()) << "the failing cycle is reported";
  EXPECT_TRUE(run.cycles.back().failure);
  EXPECT_EQ(run.cycles.back().failure_reason, failure);
  for (std::size_t i = 0; i + 1 < run.cycles.size(); ++i) EXPECT_FALSE(run.cycles[i].failure);
  EXPECT_TRUE(run.has_failure_point);
  EXPECT_EQ(run.summary.failure_x, run.failure_point.x());
  EXPECT_EQ(run.summary.failure_y, run.failure_point.y());
}

TEST(FailureTest, WalkingPastTheBoundsIsOutOfMap) {
  // The path runs on to x = 4 m, the map ends at x = 1 m.
  const RunResult run = RunScene(
      "name: oom\nbounds: {x: [-1, 1.0], y: [-2, 2]}\npath: [[0, 0], [4, 0]]\nelements: []\n",
      Named("fast_low"), 60);
  ExpectFailure(run, "out_of_map", 60);
  EXPECT_NEAR(run.failure_point.x(), 1.0, 0.05) << "at the map's edge";
  EXPECT_NEAR(run.summary.distance_m, 1.0, 0.3);
}

TEST(FailureTest, StandingHalfOverASideDropTipsOver) {
  // The robot starts on a 1 m platform whose edge runs 5 cm right of its centre line: the
  // right legs find no ground and it rolls off sideways. (With the edge 10 cm or more to the
  // right it comes down on its belly on the edge instead: fallen.)
  const RunResult run = RunScene(
      "name: side\nbounds: {x: [-2, 6], y: [-3, 3]}\npath: [[0, 0], [4, 0]]\nelements:\n"
      "  - {type: box, at: [-1.5, 1.475], length: 6, width: 3.05, height: 1.0}\n",
      Named("handcrafted"), 30);
  ExpectFailure(run, "tipped_over", 30);
  EXPECT_LT(run.failure_point.y(), -0.03) << "it went over the right edge";
}

TEST(FailureTest, WalkingOffACliffIsFallen) {
  // A 0.6 m platform ends 0.8 m ahead: the front legs step into the void and the body comes
  // down on the edge, where it rests on its belly.
  const RunResult run = RunScene(
      "name: cliff\nbounds: {x: [-2, 6], y: [-3, 3]}\npath: [[0, 0], [4, 0]]\nelements:\n"
      "  - {type: box, at: [-1.5, 0], length: 2.3, width: 3, height: 0.6}\n",
      Named("handcrafted"), 60);
  ExpectFailure(run, "fallen", 60);
  EXPECT_GT(run.failure_point.x(), 0.4) << "at the cliff";
}

TEST(FailureTest, NoFailureOnFlatGroundWithinTheBounds) {
  const RunResult run = RunScene(
      "name: ok\nbounds: {x: [-1, 3], y: [-2, 2]}\npath: [[0, 0], [1.5, 0]]\nelements: []\n",
      Named("fast_low"), 40);
  EXPECT_TRUE(run.summary.completed);
  EXPECT_TRUE(run.summary.failure.empty());
  EXPECT_FALSE(run.has_failure_point);
  for (const ExperienceRecord& c : run.cycles) EXPECT_FALSE(c.failure);
}

}  // namespace
}  // namespace bblib::sim
