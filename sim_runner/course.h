// Obstacle courses (SPEC section 8): a YAML file of ground elements (step, box, wall, ramp,
// slope, stairs, hill, obstacle_field) on a flat ground plane, the path to follow and the map
// bounds; compiled into oriented static boxes. Plain values, thread-compatible. Parsing fails
// with an InvalidArgument naming the file, line and element field.
//
//   name: transfer
//   friction: 0.8                       # Coulomb coefficient of every contact (default 0.8)
//   bounds: {x: [-1, 14], y: [-3, 3]}   # leaving them is the failure "out of map"
//   path: [[0, 0], [13, 0]]             # waypoints (m); the robot starts at the first one
//   elements:
//     - {type: step, at: [1.5, 0], heading: 0, length: 2, width: 3, height: 0.12}
//     - {type: ramp, at: [5, 0], length: 2, width: 3, rise: 0.3}
//     - {type: slope, at: [5, 0], length: 2, width: 3, angle_x: 10, angle_y: 5}
//     - {type: stairs, at: [8, 0], count: 3, rise: 0.08, run: 0.35, top_length: 1, down: true}
//     - {type: hill, at: [9, 0], up: 2, top: 1, down: 2, height: 0.3, width: 3}
//     - {type: obstacle_field, at: [10, 0], length: 3, width: 3, density: 2, min_height: 0.03,
//        max_height: 0.2, min_size: 0.1, max_size: 0.3, seed: 1}
//     - {type: wall, at: [2, 1], heading: 90, length: 2, width: 0.1, height: 0.6}
// `at` is where the element starts on its own x axis (pointing along `heading`, deg), centred
// across its `width`; `base` (m, default 0) raises it onto a platform.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/status.h"

namespace bblib::sim {

// A static box: centre, full sizes along its local axes, orientation R = Rz(yaw) Ry(pitch)
// Rx(roll) (rad).
struct TerrainBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  double yaw = 0, pitch = 0, roll = 0;
  std::string element;  // type of the element it came from, for pictures
};

struct Course {
  std::string name;
  std::string description;
  double friction = 0.8;
  double min_x = -1, max_x = 10, min_y = -3, max_y = 3;
  std::vector<Eigen::Vector2d> path;
  std::vector<TerrainBox> boxes;

  double StartYaw() const;  // direction of the first path segment
  double PathLength() const;
};

// Parses a course document; `file` names it in errors.
Result<Course> ParseCourse(const std::string& text, const std::string& file);
// Reads and parses a course file.
Result<Course> LoadCourse(const std::string& path);

}  // namespace bblib::sim
