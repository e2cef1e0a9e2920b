#include "sim_runner/stability.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bblib::sim {
namespace {

double Cross(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::vector<int> ConvexHull2D(const std::vector<Eigen::Vector3d>& points) {
  std::vector<int> order(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return points[a].x() < points[b].x() ||
           (points[a].x() == points[b].x() && points[a].y() < points[b].y());
  });
  if (order.size() < 3) return order;
  std::vector<int> hull(2 * order.size());
  std::size_t k = 0;
  // Lower then upper chain; a point making a non-left turn is dropped.
  for (int i : order) {
    while (k >= 2 && Cross(points[hull[k - 2]], points[hull[k - 1]], points[i]) <= 0) --k;
    hull[k++] = i;
  }
  for (std::size_t n = order.size() - 1, t = k + 1; n-- > 0;) {
    const int i = order[n];
    while (k >= t && Cross(points[hull[k - 2]], points[hull[k - 1]], points[i]) <= 0) --k;
    hull[k++] = i;
  }
  hull.resize(k - 1);
  return hull;
}

double StaticStabilityMargin(const std::vector<Eigen::Vector3d>& polygon,
                             const Eigen::Vector3d& com) {
  if (polygon.size() < 3) return 0;
  double margin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d& a = polygon[i];
    const Eigen::Vector3d& b = polygon[(i + 1) % polygon.size()];
    // Signed distance to the edge's line: cross(b - a, c - a) / |b - a| (left = inside for CCW).
    const double len = std::hypot(b.x() - a.x(), b.y() - a.y());
    if (len < 1e-9) continue;
    margin = std::min(margin, Cross(a, b, com) / len);
  }
  return std::isfinite(margin) ? margin : 0;
}

double ForceAngleMargin(const std::vector<Eigen::Vector3d>& polygon, const Eigen::Vector3d& com,
                        const Eigen::Vector3d& force) {
  if (polygon.size() < 3 || force.norm() < 1e-9) return 0;
  double margin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d& p = polygon[i];
    const Eigen::Vector3d& q = polygon[(i + 1) % polygon.size()];
    if ((q - p).norm() < 1e-9) continue;
    const Eigen::Vector3d axis = (q - p).normalized();
    const Eigen::Matrix3d project = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    const Eigen::Vector3d l = project * (q - com);
    const Eigen::Vector3d f = project * force;
    if (l.norm() < 1e-9 || f.norm() < 1e-9) continue;
    const Eigen::Vector3d lh = l.normalized(), fh = f.normalized();
    const double theta = std::acos(std::clamp(fh.dot(lh), -1.0, 1.0));
    // Inward normal of a counter-clockwise edge: z x axis; the force is inside when its part
    // orthogonal to l points inward.
    const Eigen::Vector3d inward = Eigen::Vector3d::UnitZ().cross(axis);
    const double sigma = (fh - fh.dot(lh) * lh).dot(inward) >= 0 ? 1.0 : -1.0;
    margin = std::min(margin, sigma * theta);
  }
  return std::isfinite(margin) ? margin * 180.0 / std::numbers::pi : 0;
}

}  // namespace bblib::sim
