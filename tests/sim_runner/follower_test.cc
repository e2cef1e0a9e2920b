// The trajectory follower and the scripted operators, without physics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "sim_runner/operator_profile.h"
#include "sim_runner/trajectory_follower.h"

namespace bblib::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(TrajectoryFollowerTest, StraightAheadGoesAtTheSpeedLimitWithoutTurning) {
  TrajectoryFollower f({{0, 0}, {10, 0}}, {});
  const MotionCommand c = f.Update({0, 0}, 0, 200);
  EXPECT_DOUBLE_EQ(c.vx_mm_s, 150) << "at most 150 mm/s";
  EXPECT_NEAR(c.turn_deg_s, 0, 1e-9);
  EXPECT_DOUBLE_EQ(f.Update({0, 0}, 0, 50).vx_mm_s, 50) << "and at most the gait's SpeedX";
}

TEST(TrajectoryFollowerTest, TurnRateSaturatesAtTenDegreesPerSecond) {
  TrajectoryFollower f({{0, 0}, {10, 0}}, {});
  const MotionCommand left = f.Update({0, -0.5}, 0, 100);  // path to the left
  EXPECT_GT(left.turn_deg_s, 0);
  EXPECT_LE(left.turn_deg_s, 10);
  const MotionCommand hard = f.Update({0, 0}, kPi / 2, 100);  // facing 90 deg off
  EXPECT_DOUBLE_EQ(hard.turn_deg_s, -10);
  EXPECT_DOUBLE_EQ(hard.vx_mm_s, 0) << "turns in place";
  FollowerSettings never;
  never.turn_in_place = false;
  TrajectoryFollower g({{0, 0}, {10, 0}}, never);
  EXPECT_DOUBLE_EQ(g.Update({0, 0}, kPi / 2, 100).vx_mm_s, 30) << "crawls instead";
}

TEST(TrajectoryFollowerTest, ProgressIsMonotoneAndEndsTheRun) {
  TrajectoryFollower f({{0, 0}, {4, 0}, {4, 4}}, {});
  f.Update({5, 0}, 0, 100);
  EXPECT_NEAR(f.progress(), 1.5, 1e-9) << "progress jumps at most 1.5 m an update";
  f.Update({2, 0.1}, 0, 100);
  EXPECT_NEAR(f.progress(), 2, 1e-9);
  EXPECT_NEAR(f.distance_to_path(), 0.1, 1e-9);
  f.Update({1, 0}, 0, 100);  // stepping back does not lose progress
  EXPECT_NEAR(f.progress(), 2, 1e-9);
  for (double y = 0; y <= 3.9; y += 0.5) f.Update({4, y}, kPi / 2, 100);
  f.Update({4, 3.9}, kPi / 2, 100);
  EXPECT_NEAR(f.progress(), 7.9, 1e-9);
  EXPECT_TRUE(f.done());
  EXPECT_EQ(f.Update({4, 3.9}, kPi / 2, 100).vx_mm_s, 0);
}

TEST(OperatorProfileTest, DeterministicPerSeedAndStylesDiffer) {
  CycleContext flat, step;
  step.ahead.step_hazard = 0.12;
  auto run = [&](const std::string& id, std::uint64_t seed) {
    auto op = OperatorProfile::Create(id, "t_" + id, seed);
    EXPECT_TRUE(op.ok());
    std::vector<Decision> out;
    for (int i = 0; i < 12; ++i) out.push_back((*op)->Choose(i < 6 ? flat : step));
    return out;
  };
  const auto a = run("op3", 4), b = run("op3", 4), c = run("op3", 5);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].params, b[i].params);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) differs |= !(a[i].params == c[i].params);
  EXPECT_TRUE(differs) << "another seed explores otherwise";
  // The tuner changes every cycle; the cautious operator raises its swing at a step.
  std::set<std::string> tuner;
  for (const Decision& d : run("op4", 1)) tuner.insert(d.name);
  EXPECT_GE(tuner.size(), 10u);
  const auto cautious = run("op1", 1);
  EXPECT_LT(cautious[0].params.swing_amplitude_mm, 130);
  EXPECT_GE(cautious[11].params.swing_amplitude_mm, 130);
  // Every choice is within the table's ranges, and names are reused for equal parameters.
  for (const Decision& d : run("op3", 9))
    EXPECT_TRUE(GaitParamsFromParameters(GaitParamsToParameters(d.params)).ok()) << d.name;
  EXPECT_EQ(cautious[0].name, cautious[1].name);
  EXPECT_FALSE(OperatorProfile::Create("op6", "x", 1).ok());
}

}  // namespace
}  // namespace bblib::sim
