// The walking-pattern generator and the leg kinematics, without physics.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_runner/gait_generator.h"
#include "sim_runner/gait_params.h"
#include "sim_runner/leg_kinematics.h"

namespace bblib::sim {
namespace {

TEST(LegKinematicsTest, InverseThenForwardRoundTrips) {
  const LegGeometry g;
  const GaitGenerator gait(g, GaitParams{});
  for (int leg = 0; leg < kLegs; ++leg) {
    for (double dx : {-0.12, 0.0, 0.12}) {
      for (double dz : {0.0, 0.1, 0.2}) {
        const Eigen::Vector3d target = gait.Neutral(leg) + Eigen::Vector3d(dx, 0.03, dz);
        LegAngles q;
        ASSERT_TRUE(LegInverse(g, leg, target, &q)) << leg;
        EXPECT_LT((LegForward(g, leg, q) - target).norm(), 1e-9) << leg;
        EXPECT_LT(q[2], 0) << "knee up";
      }
    }
  }
}

TEST(LegKinematicsTest, UnreachableTargetIsPulledIntoTheWorkspace) {
  const LegGeometry g;
  LegAngles q;
  const Eigen::Vector3d far = g.Hip(1) + Eigen::Vector3d(0, 2.0, 0);
  EXPECT_FALSE(LegInverse(g, 1, far, &q));
  const double reach = (LegForward(g, 1, q) - g.Hip(1)).norm();
  EXPECT_NEAR(reach, g.coxa_length + g.femur_length + g.tibia_length, 1e-4);
}

TEST(GaitGeneratorTest, TripodHasHalfDutyAndAlternatingGroups) {
  GaitGenerator gait(LegGeometry{}, GaitParams{});
  EXPECT_DOUBLE_EQ(gait.SwingFraction(), 0.5);
  EXPECT_DOUBLE_EQ(gait.DutyFactor(), 0.5);
  EXPECT_NEAR(gait.Period(), 3.6, 1e-12);  // (200 + 1400 + 200) ms / 0.5
  gait.Advance(0.5, {50, 0, 0});
  // L1, R2, L3 swing together, the other tripod stands.
  EXPECT_TRUE(gait.InSwing(0) && gait.InSwing(4) && gait.InSwing(2));
  EXPECT_FALSE(gait.InSwing(3) || gait.InSwing(1) || gait.InSwing(5));
}

TEST(GaitGeneratorTest, WaveGaitSwingsOneLegAtATime) {
  GaitParams p;
  p.phase_shift = 1.0;
  GaitGenerator gait(LegGeometry{}, p);
  EXPECT_NEAR(gait.DutyFactor(), 5.0 / 6, 1e-12);
  for (int i = 0; i < 60; ++i) {
    gait.Advance(gait.Period() / 60, {50, 0, 0});
    int swinging = 0;
    for (int leg = 0; leg < kLegs; ++leg) swinging += gait.InSwing(leg) ? 1 : 0;
    EXPECT_LE(swinging, 1);
  }
}

TEST(GaitGeneratorTest, CycleEndsOncePerPeriod) {
  GaitGenerator gait(LegGeometry{}, GaitParams{});
  int cycles = 0;
  const double dt = 0.002;
  for (int i = 0; i < static_cast<int>(3 * gait.Period() / dt) + 1; ++i)
    cycles += gait.Advance(dt, {50, 0, 0}) ? 1 : 0;
  EXPECT_EQ(cycles, 3);
}

TEST(GaitGeneratorTest, LiftFirstSwingReachesAmplitudeBeforeAdvancing) {
  GaitParams p;
  p.swing_amplitude_mm = 140;
  GaitGenerator gait(LegGeometry{}, p);
  const double z_stance = gait.Neutral(0).z();
  const double dt = 0.002;
  double x_at_lift_end = 0, max_z = -1, x_start = gait.FeetLevel()[0].x();
  for (double t = dt; t < 1.8; t += dt) {  // leg 0 swings in [0, 1.8) s
    gait.Advance(dt, {100, 0, 0});
    max_z = std::max(max_z, gait.FeetLevel()[0].z());
    if (std::abs(t - 0.2) < dt / 2) x_at_lift_end = gait.FeetLevel()[0].x();
  }
  EXPECT_NEAR(max_z - z_stance, 0.140, 1e-6);
  EXPECT_NEAR(x_at_lift_end, x_start, 1e-9) << "the foot rises straight up first";
  // At touchdown the foot is LengthFactor of the stroke ahead of neutral: 0.5 * 1.8 s * 0.1 m/s.
  gait.Advance(0.01, {100, 0, 0});
  EXPECT_NEAR(gait.FeetLevel()[0].x() - gait.Neutral(0).x(), 0.09, 0.003);
  EXPECT_NEAR(gait.FeetLevel()[0].z(), z_stance, 1e-3);
}

TEST(GaitGeneratorTest, StanceFeetMoveAgainstTheCommand) {
  GaitGenerator gait(LegGeometry{}, GaitParams{});
  gait.Advance(0.01, {100, 0, 0});
  const double x = gait.FeetLevel()[3].x();  // R1 stands at the start
  gait.Advance(0.5, {100, 0, 0});
  EXPECT_NEAR(gait.FeetLevel()[3].x() - x, -0.05, 1e-9);
  // Turning left (counter-clockwise), the ground under the left side moves forward relative
  // to the body and under the right side backwards: dx = w y dt.
  const double left = gait.FeetLevel()[1].x(), right = gait.FeetLevel()[3].x();
  gait.Advance(0.1, {0, 0, 10});
  EXPECT_GT(gait.FeetLevel()[1].x(), left);
  EXPECT_LT(gait.FeetLevel()[3].x(), right);
}

TEST(GaitParamsTest, UnknownAndMissingParametersKeepDefaults) {
  std::vector<std::string> ignored;
  Result<GaitParams> p = GaitParamsFromParameters(
      {{"walking_speed.SpeedX", 120}, {"posture.Unknown", 3}}, &ignored);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->speed_x_mm_s, 120);
  EXPECT_EQ(p->body_height_m, 0.25);
  ASSERT_EQ(ignored.size(), 1u);
  EXPECT_EQ(ignored[0], "posture.Unknown");
  // Round trip through a parameter map.
  Result<GaitParams> back = GaitParamsFromParameters(GaitParamsToParameters(*p));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, *p);
}

TEST(GaitParamsTest, OutOfRangeValueNamesTheParameter) {
  Result<GaitParams> p = GaitParamsFromParameters({{"posture.BodyHeight", 0.9}});
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(p.status().details().at("field"), "/parameters/posture.BodyHeight");
}

}  // namespace
}  // namespace bblib::sim
