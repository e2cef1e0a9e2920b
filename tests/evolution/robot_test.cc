// The segmented robot in real ODE (evolution/segmented_robot.h) on staged scenes: a front foot
// on the target, the target 6 m away, the target at a known distance, the regime 1 pose, and
// standing without falling through the ground.
#include "evolution/segmented_robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "evolution/episode.h"
#include "evolution/ode_scope.h"

namespace bblib::evolution {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SegmentedRobotTest, TargetSixMetresAwayReadsZeroOnEveryDistanceSensor) {
  OdeScope ode;
  RobotDimensions dims;
  SceneOptions scene;
  scene.target_distance = 6;
  SegmentedWorld world(dims, scene);
  world.Collide();
  SensorReading r = world.Sense();
  for (int l = 0; l < kLegs; ++l) {
    EXPECT_EQ(r.distance[l], 0) << "leg " << l;
    EXPECT_TRUE(r.touch[l]) << "every foot stands on the ground at the start, leg " << l;
  }
  EXPECT_EQ(r.back_distance, 0);
  EXPECT_EQ(world.TargetHeight(), 0);
}

TEST(SegmentedRobotTest, DistanceSensorsFollowTheFiveMetreRamp) {
  OdeScope ode;
  RobotDimensions dims;
  SceneOptions scene;
  scene.target_distance = 2;
  SegmentedWorld world(dims, scene);
  // Target near face at x = 1.5 L + 2 = 2.6 m; the front-left foot centre is at
  // x = 1.5 L - leg_radius = 0.575, y = 0.185 (0.085 outside the target's half width),
  // z = foot_radius - 0.001 = 0.039 (within the target's height).
  const double dx = 2.6 - 0.575, dy = 0.185 - 0.1;
  const double expected = 1 - std::sqrt(std::sqrt(dx * dx + dy * dy) / 5);
  SensorReading r = world.Sense();
  EXPECT_NEAR(r.distance[0], expected, 1e-9);
  EXPECT_NEAR(r.distance[1], expected, 1e-9);
  EXPECT_LT(r.distance[2], r.distance[0]) << "middle feet are further away";
  EXPECT_GT(r.back_distance, 0);
  EXPECT_LT(r.back_distance, r.distance[0]);
}

TEST(SegmentedRobotTest, FootOnTheTargetTouchesAndReadsNearOne) {
  OdeScope ode;
  RobotDimensions dims;
  SceneOptions scene;
  scene.target_distance = 1;
  SegmentedWorld world(dims, scene);
  const double cx = 1.5 * dims.segment_length + 1 + dims.target_size / 2;
  // Front-left foot resting on the target's top face; front-right foot up in the air, 0.5 m
  // beside the target.
  world.PlaceFoot(0, cx, 0, dims.target_size + dims.foot_radius - 0.002);
  world.PlaceFoot(1, cx, -0.6, 0.5);
  world.Collide();
  SensorReading r = world.Sense();
  EXPECT_TRUE(r.touch[0]);
  EXPECT_FALSE(r.touch[1]);
  EXPECT_TRUE(r.body_touches_target);
  // The foot centre is 0.038 m above the top face: D = 1 - sqrt(0.038 / 5) = 0.9128.
  EXPECT_NEAR(r.distance[0], 1 - std::sqrt(0.038 / 5), 1e-9);
  EXPECT_GT(r.distance[0], kGraspDistance);
  // 0.5 m beside the target's side face at y = -0.1 and 0.3 m above its top: d = sqrt(0.25+0.09).
  EXPECT_NEAR(r.distance[1], 1 - std::sqrt(std::sqrt(0.5 * 0.5 + 0.3 * 0.3) / 5), 1e-9);
  EXPECT_LT(r.distance[1], kGraspDistance);
}

TEST(SegmentedRobotTest, RegimeOneStartsWithTheFrontSegmentFoldedUp) {
  OdeScope ode;
  RobotDimensions dims;
  SceneOptions scene;
  scene.front_raised = true;
  SegmentedWorld world(dims, scene);
  EXPECT_NEAR(world.JointAngle(12), kPi / 2, 1e-6);
  EXPECT_NEAR(world.JointAngle(13), 0, 1e-9);
  world.Collide();
  SensorReading r = world.Sense();
  EXPECT_FALSE(r.touch[0]) << "front feet point forward, in the air";
  EXPECT_FALSE(r.touch[1]);
  EXPECT_TRUE(r.touch[2]);
  EXPECT_NEAR(r.angle[12], 1, 1e-6);
}

TEST(SegmentedRobotTest, StandsOnItsLegsAndStopsWhenCommandsHold) {
  OdeScope ode;
  RobotDimensions dims;
  SceneOptions scene;
  scene.target_distance = 3;
  SegmentedWorld world(dims, scene);
  std::array<double, kMotors> hold{};
  hold.fill(0.5);   // legs perpendicular
  hold[12] = 0;     // body flat
  hold[13] = 0;
  for (int k = 0; k < 200; ++k) world.Step(hold);
  SensorReading r = world.Sense();
  for (int l = 0; l < kLegs; ++l) EXPECT_TRUE(r.touch[l]) << "leg " << l;
  for (int m = 0; m < 12; ++m) EXPECT_NEAR(world.JointAngle(m), 0, 0.05) << "motor " << m;
  EXPECT_LT(world.MaxRobotSpeed(), kStillSpeed);
  EXPECT_NEAR(world.time(), 2.0, 1e-9);
  // Folding the front segment up lifts the front feet off the ground.
  hold[12] = 1;
  for (int k = 0; k < 150; ++k) world.Step(hold);
  EXPECT_GT(world.JointAngle(12), 1.2);
  r = world.Sense();
  EXPECT_FALSE(r.touch[0]);
  EXPECT_FALSE(r.touch[1]);
  EXPECT_TRUE(r.touch[4]);
  // And the rear joint folds the rear segment up (its legs sit at the hinge, so where its feet
  // end up depends on how the robot tips: not checked).
  hold[12] = 0;
  hold[13] = 1;
  for (int k = 0; k < 150; ++k) world.Step(hold);
  EXPECT_GT(world.JointAngle(13), 1.2);
  EXPECT_LT(world.JointAngle(12), 0.2);
}

}  // namespace
}  // namespace bblib::evolution
