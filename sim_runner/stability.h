// Stability margins over a support polygon (the convex hull of the feet on the ground):
// the static stability margin (McGhee and Frank 1968: the distance from the centre of mass's
// vertical projection to the nearest edge of the polygon, negative outside) and the
// force-angle stability margin (Papadopoulos and Rey 1996: the smallest angle between the net
// force on the centre of mass and the vectors from it to the polygon's tip-over axes).
// Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace bblib::sim {

// Convex hull (Andrew's monotone chain) of the points' x and y, counter-clockwise, collinear
// points dropped. Indices into `points`.
std::vector<int> ConvexHull2D(const std::vector<Eigen::Vector3d>& points);

// Signed distance (m) from (com.x, com.y) to the nearest edge of the polygon given by the hull
// points in counter-clockwise order; positive inside. 0 for fewer than 3 points.
double StaticStabilityMargin(const std::vector<Eigen::Vector3d>& polygon,
                             const Eigen::Vector3d& com);

// Force-angle margin (deg): min over the tip-over axes i (polygon edges) of
// theta_i = sigma_i acos(f_i . l_i / |f_i| |l_i|), with l_i and f_i the vector from the centre
// of mass to axis i and the net force, both with their components along the axis removed, and
// sigma_i = -1 when the force points outside the axis. `force` is m (g - a). 0 for fewer than
// 3 points.
double ForceAngleMargin(const std::vector<Eigen::Vector3d>& polygon, const Eigen::Vector3d& com,
                        const Eigen::Vector3d& force);

}  // namespace bblib::sim
