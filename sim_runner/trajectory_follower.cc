#include "sim_runner/trajectory_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace bblib::sim {

TrajectoryFollower::TrajectoryFollower(std::vector<Eigen::Vector2d> path,
                                       const FollowerSettings& settings)
    : path_(std::move(path)), settings_(settings) {
  cumulative_.push_back(0);
  for (std::size_t i = 1; i < path_.size(); ++i)
    cumulative_.push_back(cumulative_.back() + (path_[i] - path_[i - 1]).norm());
  length_ = cumulative_.back();
}

Eigen::Vector2d TrajectoryFollower::PointAt(double s) const {
  s = std::clamp(s, 0.0, length_);
  for (std::size_t i = 1; i < path_.size(); ++i) {
    if (s <= cumulative_[i] || i + 1 == path_.size()) {
      const double seg = cumulative_[i] - cumulative_[i - 1];
      const double t = seg > 0 ? (s - cumulative_[i - 1]) / seg : 0;
      return path_[i - 1] + std::clamp(t, 0.0, 1.0) * (path_[i] - path_[i - 1]);
    }
  }
  return path_.back();
}

MotionCommand TrajectoryFollower::Update(const Eigen::Vector2d& position, double yaw,
                                         double speed_limit_mm_s) {
  // Closest point within a window of [progress - 0.5 m, progress + 1.5 m] of the path.
  double best = std::numeric_limits<double>::infinity(), best_s = progress_;
  for (std::size_t i = 1; i < path_.size(); ++i) {
    if (cumulative_[i] < progress_ - 0.5 || cumulative_[i - 1] > progress_ + 1.5) continue;
    const Eigen::Vector2d a = path_[i - 1], b = path_[i];
    const double seg = (b - a).norm();
    const double t = seg > 0 ? std::clamp((position - a).dot(b - a) / (seg * seg), 0.0, 1.0) : 0;
    const double d = (a + t * (b - a) - position).norm();
    if (d < best) best = d, best_s = cumulative_[i - 1] + t * seg;
  }
  distance_ = best;
  progress_ = std::max(progress_, std::min(best_s, progress_ + 1.5));
  // Pure pursuit: heading error to the look-ahead point.
  const Eigen::Vector2d target = PointAt(progress_ + settings_.lookahead_m);
  const Eigen::Vector2d to = target - position;
  const double error_deg =
      std::remainder(std::atan2(to.y(), to.x()) - yaw, 2 * std::numbers::pi) * 180 /
      std::numbers::pi;
  MotionCommand c;
  c.turn_deg_s = std::clamp(settings_.turn_gain * error_deg, -settings_.max_turn_deg_s,
                            settings_.max_turn_deg_s);
  const double speed = std::min(settings_.max_speed_mm_s, speed_limit_mm_s);
  if (done()) return MotionCommand{};
  if (std::abs(error_deg) > settings_.turn_in_place_deg) {
    c.vx_mm_s = settings_.turn_in_place ? 0 : std::min(settings_.crawl_mm_s, speed);
  } else {
    // Slow down in proportion to the error: v = v_max cos(error).
    c.vx_mm_s = speed * std::cos(error_deg * std::numbers::pi / 180);
  }
  return c;
}

}  // namespace bblib::sim
