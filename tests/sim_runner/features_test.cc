// Terrain features on synthetic height maps with known answers, and the stability margins on
// known polygons.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_runner/grid_map.h"
#include "sim_runner/stability.h"
#include "sim_runner/terrain_features.h"

namespace bblib::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

TerrainFeatures FeaturesOf(GridMap::HeightFunction h, Eigen::Vector2d at = {0, 0},
                           double heading = 0, double roll = 0, double pitch = 0) {
  GridMap map(std::move(h), 0.08, 0.0, 1);
  return ComputeTerrainFeatures(ExtractRoi(map, at, heading, 0.18), roll, pitch);
}

TEST(TerrainFeaturesTest, FlatGroundGivesZeros) {
  const TerrainFeatures f = FeaturesOf([](double, double) { return 0.0; });
  EXPECT_EQ(f.step_hazard, 0);
  EXPECT_NEAR(f.slope_x, 0, 1e-9);
  EXPECT_NEAR(f.slope_y, 0, 1e-9);
  EXPECT_NEAR(f.roughness, 0, 1e-9);
}

TEST(TerrainFeaturesTest, TenDegreePlaneGivesSlopeTen) {
  const double a = std::tan(10 * kDeg);
  const TerrainFeatures f = FeaturesOf([a](double x, double) { return a * x; }, {0.37, -0.21});
  EXPECT_NEAR(f.slope_x, 10, 1e-6);
  EXPECT_NEAR(f.slope_y, 0, 1e-6);
  EXPECT_NEAR(f.roughness, 0, 1e-6);
  EXPECT_EQ(f.step_hazard, 0) << "8 cm cells of a 10 deg plane differ by 1.4 cm < min_diff";
  // The same plane seen while moving along +y: it rises to the right of the motion.
  const TerrainFeatures side =
      FeaturesOf([a](double x, double) { return a * x; }, {0, 0}, std::numbers::pi / 2);
  EXPECT_NEAR(side.slope_x, 0, 1e-6);
  EXPECT_NEAR(side.slope_y, -10, 1e-6);
}

TEST(TerrainFeaturesTest, TenCentimetreStepAheadGivesHazardPointOne) {
  const TerrainFeatures f = FeaturesOf([](double x, double) { return x > 0.3 ? 0.10 : 0.0; });
  EXPECT_NEAR(f.step_hazard, 0.10, 1e-9);
  EXPECT_GT(f.roughness, 0.1);
  EXPECT_GT(f.slope_x, 0);
}

TEST(TerrainFeaturesTest, StepDownOnlyGivesNegativeHazard) {
  const TerrainFeatures f = FeaturesOf([](double x, double) { return x > 0.3 ? -0.10 : 0.0; });
  EXPECT_NEAR(f.step_hazard, -0.10, 1e-9);
}

TEST(TerrainFeaturesTest, PositiveStepIsPreferredToALargerNegativeOne) {
  const TerrainFeatures f = FeaturesOf([](double x, double) {
    return x > 0.3 ? 0.06 : x > -0.1 ? 0.0 : 0.15;  // a 15 cm drop behind, 6 cm step ahead
  });
  EXPECT_NEAR(f.step_hazard, 0.06, 1e-9);
}

TEST(TerrainFeaturesTest, StepHazardIsMeasuredInTheRobotFrame) {
  // A 25 deg ramp: 8 cm cells differ by 3.7 cm > min_diff for a level robot, but a robot
  // pitched nose up with the ramp sees no step; the slope is measured against gravity.
  const double a = std::tan(25 * kDeg);
  const auto ramp = [a](double x, double) { return a * x; };
  EXPECT_NEAR(FeaturesOf(ramp).step_hazard, 0.08 * a, 1e-9);
  const TerrainFeatures aligned = FeaturesOf(ramp, {0, 0}, 0, 0, -25 * kDeg);
  EXPECT_EQ(aligned.step_hazard, 0);
  EXPECT_NEAR(aligned.slope_x, 25, 1e-6);
}

TEST(TerrainFeaturesTest, RoughnessIsTheResidualStdOverMaxStep) {
  // Alternating +-2 cm checkerboard: residual std 2 cm, roughness 0.02 / 0.20.
  const TerrainFeatures f = FeaturesOf([](double x, double y) {
    const long i = std::lround(std::floor(x / 0.08)), j = std::lround(std::floor(y / 0.08));
    return (i + j) % 2 == 0 ? 0.02 : -0.02;
  });
  EXPECT_NEAR(f.roughness, 0.1, 0.01);
}

TEST(GridMapTest, NoiseIsRepeatableAndIndependentOfOrder) {
  GridMap a([](double, double) { return 0.0; }, 0.08, 0.005, 42);
  GridMap b([](double, double) { return 0.0; }, 0.08, 0.005, 42);
  const double first = a.At(1.0, 2.0);
  b.At(-3, 4);
  EXPECT_EQ(b.At(1.0, 2.0), first);
  EXPECT_EQ(a.At(1.01, 2.01), first) << "same cell";
  double sum2 = 0;
  for (int i = 0; i < 400; ++i) sum2 += a.At(i * 0.08, 0.5) * a.At(i * 0.08, 0.5);
  EXPECT_NEAR(std::sqrt(sum2 / 400), 0.005, 0.001);
}

std::vector<Eigen::Vector3d> Square(double half) {
  return {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
}

TEST(StabilityTest, StaticMarginOfASquare) {
  EXPECT_NEAR(StaticStabilityMargin(Square(1), {0, 0, 1}), 1.0, 1e-12);
  EXPECT_NEAR(StaticStabilityMargin(Square(1), {0.7, 0.2, 1}), 0.3, 1e-12);
  EXPECT_NEAR(StaticStabilityMargin(Square(1), {1.5, 0, 1}), -0.5, 1e-12);
  EXPECT_EQ(StaticStabilityMargin({{0, 0, 0}, {1, 0, 0}}, {0, 0, 0}), 0);
}

TEST(StabilityTest, StaticMarginOfAnEquilateralTriangleIsItsInradius) {
  const double s = 0.6, r = s / (2 * std::sqrt(3.0));
  const std::vector<Eigen::Vector3d> tri = {
      {0, 0, 0}, {s, 0, 0}, {s / 2, s * std::sqrt(3.0) / 2, 0}};
  const Eigen::Vector3d centroid(s / 2, r, 0.3);
  EXPECT_NEAR(StaticStabilityMargin(tri, centroid), r, 1e-12);
}

TEST(StabilityTest, ForceAngleOfASquare) {
  const Eigen::Vector3d g(0, 0, -200);
  // Centre of mass 1 m above the centre of a 2 m square: 45 deg to every edge.
  EXPECT_NEAR(ForceAngleMargin(Square(1), {0, 0, 1}, g), 45, 1e-9);
  // Higher up the margin shrinks: atan(1 / 2).
  EXPECT_NEAR(ForceAngleMargin(Square(1), {0, 0, 2}, g), std::atan(0.5) / kDeg, 1e-9);
  // A force pointing outside the polygon gives a negative margin.
  EXPECT_LT(ForceAngleMargin(Square(1), {0, 0, 1}, {300, 0, -200}), 0);
}

TEST(StabilityTest, HullDropsInteriorPointsAndIsCounterClockwise) {
  std::vector<Eigen::Vector3d> pts = Square(1);
  pts.push_back({0.1, 0.2, 0});
  const std::vector<int> hull = ConvexHull2D(pts);
  ASSERT_EQ(hull.size(), 4u);
  std::vector<Eigen::Vector3d> polygon;
  for (int i : hull) polygon.push_back(pts[i]);
  EXPECT_GT(StaticStabilityMargin(polygon, {0, 0, 0}), 0) << "inside is positive: CCW";
}

}  // namespace
}  // namespace bblib::sim
