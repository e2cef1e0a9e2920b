#include "sim_runner/terrain_features.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bblib::sim {

Roi ExtractRoi(GridMap& map, const Eigen::Vector2d& position, double heading, double travel,
               const RoiSettings& settings) {
  Roi roi;
  roi.cell = map.cell_size();
  const double length = settings.behind + settings.ahead + std::max(travel, 0.0);
  roi.nx = static_cast<int>(std::ceil(length / roi.cell));
  roi.ny = static_cast<int>(std::ceil(2 * settings.half_width / roi.cell));
  roi.x0 = -settings.behind + roi.cell / 2;
  roi.y0 = -settings.half_width + roi.cell / 2;
  roi.height.resize(static_cast<std::size_t>(roi.nx * roi.ny));
  const double c = std::cos(heading), s = std::sin(heading);
  // Each ROI cell reads the map cell under its centre (motion frame -> world).
  for (int j = 0; j < roi.ny; ++j) {
    for (int i = 0; i < roi.nx; ++i) {
      const double x = roi.X(i), y = roi.Y(j);
      roi.height[static_cast<std::size_t>(j * roi.nx + i)] =
          map.At(position.x() + c * x - s * y, position.y() + s * x + c * y);
    }
  }
  return roi;
}

TerrainFeatures ComputeTerrainFeatures(const Roi& roi, double roll, double pitch,
                                       const FeatureSettings& settings) {
  TerrainFeatures out;
  const int n = roi.nx * roi.ny;
  if (roi.nx < 2 || roi.ny < 1) return out;
  // Step hazard in the robot's frame: z' = (R^T p).z with R = R_y(pitch) R_x(roll).
  const double cp = std::cos(pitch), sp = std::sin(pitch), cr = std::cos(roll),
               sr = std::sin(roll);
  auto robot_z = [&](int i, int j) {
    const double x = roi.X(i), y = roi.Y(j), z = roi.At(i, j);
    // Row 3 of R^T = column 3 of R = (cr sp... ): R e_z components.
    return sp * cr * x - sr * y + cp * cr * z;
  };
  double hazard = 0;
  for (int j = 0; j < roi.ny; ++j) {
    for (int i = 0; i + 1 < roi.nx; ++i) {
      double diff = robot_z(i + 1, j) - robot_z(i, j);
      if (std::abs(diff) < settings.min_diff) diff = 0;
      if (diff > 0) {
        hazard = std::max(diff, hazard);
      } else if (hazard <= 0) {
        hazard = std::min(diff, hazard);
      }
    }
  }
  out.step_hazard = hazard;
  // Least-squares plane z = a x + b y + c by the normal equations (A^T A) p = A^T z.
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd z(n);
  for (int j = 0; j < roi.ny; ++j) {
    for (int i = 0; i < roi.nx; ++i) {
      const int k = j * roi.nx + i;
      a.row(k) << roi.X(i), roi.Y(j), 1.0;
      z(k) = roi.At(i, j);
    }
  }
  const Eigen::Vector3d p = (a.transpose() * a).ldlt().solve(a.transpose() * z);
  constexpr double kRadToDeg = 180.0 / std::numbers::pi;
  out.slope_x = std::atan(p(0)) * kRadToDeg;
  out.slope_y = std::atan(p(1)) * kRadToDeg;
  // Roughness: std of the distances to the plane, (z - a x - b y - c) / sqrt(1 + a^2 + b^2).
  const Eigen::VectorXd residual = (z - a * p) / std::sqrt(1 + p(0) * p(0) + p(1) * p(1));
  const double mean = residual.mean();
  const double var = (residual.array() - mean).square().mean();
  out.roughness = std::sqrt(var) / settings.max_step_height;
  return out;
}

}  // namespace bblib::sim
