// Short physics runs with the real ODE world: the handcrafted pattern walks on flat ground,
// stays upright and draws 100-150 W; on `transfer` the swing amplitude decides the 12 cm step.
#include <gtest/gtest.h>

#include "sim_runner/configuration_file.h"
#include "sim_runner/simulation.h"

namespace bblib::sim {
namespace {

Course CourseNamed(const std::string& name) {
  Result<Course> c = LoadCourse(*ResolveDataFile(name, "courses"));
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return *c;
}

RunResult Walk(const std::string& course, const Decision& d, double seconds) {
  OdeThreadScope ode;
  SimulationOptions options;
  options.max_time = seconds;
  options.source = "test";
  FixedChooser chooser(d);
  Simulation sim(CourseNamed(course), options);
  Result<RunResult> r = sim.Run(chooser, nullptr);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

Decision Handcrafted() {
  Result<NamedGait> g = LoadConfiguration("handcrafted");
  EXPECT_TRUE(g.ok());
  return {g->name, g->params};
}

TEST(PhysicsTest, HandcraftedWalksOnFlatGroundUprightAtAbout120Watts) {
  const RunResult r = Walk("flat", Handcrafted(), 30);
  EXPECT_TRUE(r.summary.failure.empty()) << r.summary.failure;
  EXPECT_GT(r.summary.distance_m, 1.0);
  ASSERT_GE(r.cycles.size(), 7u);
  for (const ExperienceRecord& c : r.cycles) {
    EXPECT_FALSE(c.failure);
    EXPECT_GT(c.result.mean[kPower], 100) << c.cycle;
    EXPECT_LT(c.result.mean[kPower], 150) << c.cycle;
    EXPECT_GT(c.result.mean[kSsm], 100) << "tripod support keeps the centre of mass inside";
    EXPECT_NEAR(c.result.state[kStepHazard], 0, 1e-9);
    EXPECT_LT(std::abs(c.result.state[kSlopeX]), 2);
  }
  // Steady cycles: speed near the command, posture near the parameters.
  const CycleResult& steady = r.cycles[3].result;
  EXPECT_NEAR(steady.mean[kVelocityX], 50, 7);
  EXPECT_NEAR(steady.mean[kBodyHeight], 250, 20);
  EXPECT_NEAR(steady.mean[kBodyWidth], 840, 30);
  EXPECT_NEAR(steady.mean[kTurnRate], 0, 1);
  EXPECT_GT(steady.mean[kEpd], 0.5);
  EXPECT_LT(steady.mean[kEpd], 0.9);
}

TEST(PhysicsTest, SameSeedSameRun) {
  const RunResult a = Walk("flat", Handcrafted(), 8);
  const RunResult b = Walk("flat", Handcrafted(), 8);
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  for (std::size_t i = 0; i < a.cycles.size(); ++i)
    EXPECT_EQ(a.cycles[i].result.mean, b.cycles[i].result.mean);
}

// On transfer (a 12 cm step at 1.5 m): a 100 mm swing stops at the riser, lift-first swings
// of 130 mm and more climb it; the body has then passed the step when its centre is at 2.6 m.
struct StepCase {
  double amplitude;
  bool lift_first;
};

RunResult TransferRun(const StepCase& c) {
  Decision d = Handcrafted();
  d.params.swing_amplitude_mm = c.amplitude;
  d.params.lift_first = c.lift_first;
  d.name = "amp" + std::to_string(static_cast<int>(c.amplitude));
  return Walk("transfer", d, 60);
}

double TransferDistance(const StepCase& c) { return TransferRun(c).summary.distance_m; }

TEST(PhysicsTest, HundredMillimetreSwingsStopAtTheTwelveCentimetreStep) {
  for (const StepCase& c : {StepCase{100, true}, StepCase{100, false}}) {
    const RunResult run = TransferRun(c);
    const double d = run.summary.distance_m;
    EXPECT_GT(d, 0.9) << "it walked up to the riser";
    EXPECT_LT(d, 1.3) << "lift first " << c.lift_first << ": stopped at the riser";
  }
}

TEST(PhysicsTest, NoProgressAtTheRiserIsTheStuckFailure) {
  // Without 5 cm of progress for 30 s the run ends as "stuck", and the last cycle's experience
  // carries the failure.
  Decision d = Handcrafted();
  d.params.swing_amplitude_mm = 100;
  d.name = "amp100";
  const RunResult run = Walk("transfer", d, 150);
  EXPECT_FALSE(run.summary.completed);
  EXPECT_EQ(run.summary.failure, "stuck");
  ASSERT_FALSE(run.cycles.empty());
  EXPECT_TRUE(run.cycles.back().failure);
  EXPECT_EQ(run.cycles.back().failure_reason, "stuck");
  EXPECT_LT(run.summary.time_s, 150) << "the failure ends the run before max-time";
  EXPECT_TRUE(run.has_failure_point);
}

TEST(PhysicsTest, LiftFirstSwingsOf140And150MillimetresClimbIt) {
  for (const StepCase& c : {StepCase{140, true}, StepCase{150, true}})
    EXPECT_GT(TransferDistance(c), 2.6) << c.amplitude << " mm";
}

}  // namespace
}  // namespace bblib::sim
