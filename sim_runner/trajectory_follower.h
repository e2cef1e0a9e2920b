// Turns a path (waypoints) into motion commands, as the paper's trajectory follower: at most
// 150 mm/s forward and 10 deg/s turning. Pure pursuit on a look-ahead point along the path;
// the turn rate is proportional to the heading error and saturates; with a large error it
// turns in place (unless told never to, then it keeps a crawl speed). Tracks the progress
// along the path monotonically (so a path that passes near itself does not jump ahead).
// Owns a copy of the path; thread-compatible; never fails.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sim_runner/gait_generator.h"

namespace bblib::sim {

struct FollowerSettings {
  double max_speed_mm_s = 150;
  double max_turn_deg_s = 10;
  double lookahead_m = 0.6;
  double turn_gain = 0.6;            // deg/s of turn per deg of heading error
  double turn_in_place_deg = 35;     // heading error above which it stops and turns
  bool turn_in_place = true;
  double crawl_mm_s = 30;            // speed while turning hard without turning in place
};

class TrajectoryFollower {
 public:
  TrajectoryFollower(std::vector<Eigen::Vector2d> path, const FollowerSettings& settings);

  // The command for a robot at `position` with heading `yaw` (rad) whose gait walks at most
  // `speed_limit_mm_s`. Updates the progress.
  MotionCommand Update(const Eigen::Vector2d& position, double yaw, double speed_limit_mm_s);

  double progress() const { return progress_; }          // m along the path
  double path_length() const { return length_; }
  double distance_to_path() const { return distance_; }  // m, at the last Update
  bool done() const { return progress_ >= length_ - 0.25; }
  const FollowerSettings& settings() const { return settings_; }
  void set_settings(const FollowerSettings& s) { settings_ = s; }

  // Point of the path at arc length s (clamped).
  Eigen::Vector2d PointAt(double s) const;

 private:
  std::vector<Eigen::Vector2d> path_;
  std::vector<double> cumulative_;
  FollowerSettings settings_;
  double length_ = 0;
  double progress_ = 0;
  double distance_ = 0;
};

}  // namespace bblib::sim
