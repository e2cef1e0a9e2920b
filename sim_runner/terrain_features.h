// State context features from the grid map (paper section III): the region of interest (ROI),
// a grid of 8 cm cells in the motion frame (x along the direction of motion, y to its left,
// z up along gravity) under the robot and ahead of it for the next step cycle, and from it
//  - step hazard: the paper's algorithm over neighbour differences along the motion direction
//    in the robot's frame, |diff| < min_diff counted as 0, a positive step preferred to any
//    negative one (the paper's listing starts at 0 and tests `step_hazard < 0`, which would
//    never record a negative step; it is read here as `<= 0`, as its text intends);
//  - slope x and slope y: a least-squares plane z = a x + b y + c (Eigen), slope_x =
//    atan(a), slope_y = atan(b) in degrees (positive uphill ahead / to the left);
//  - roughness: the std of the cells' distances to that plane, divided by the robot's maximum
//    step height. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sim_runner/grid_map.h"

namespace bblib::sim {

struct RoiSettings {
  double behind = 0.40;    // m behind the body centre
  double ahead = 0.45;     // m ahead of the body centre, plus the next cycle's travel
  double half_width = 0.40;
};

struct FeatureSettings {
  double min_diff = 0.03;         // m: smaller neighbour differences count as flat
  double max_step_height = 0.20;  // m: roughness normaliser
};

// The ROI: heights (m, world z) of a grid in the motion frame, row-major, x fastest.
struct Roi {
  int nx = 0, ny = 0;
  double cell = 0.08;
  double x0 = 0, y0 = 0;  // motion-frame coordinates of cell (0, 0)'s centre
  std::vector<double> height;
  double At(int i, int j) const { return height[static_cast<std::size_t>(j * nx + i)]; }
  double X(int i) const { return x0 + i * cell; }
  double Y(int j) const { return y0 + j * cell; }
};

struct TerrainFeatures {
  double step_hazard = 0;  // m
  double slope_x = 0;      // deg
  double slope_y = 0;      // deg
  double roughness = 0;    // 1
};

// Samples the ROI from the map around `position` (x, y) with the motion direction `heading`
// (rad); `travel` (m) is how far the robot goes in the next step cycle.
Roi ExtractRoi(GridMap& map, const Eigen::Vector2d& position, double heading, double travel,
               const RoiSettings& settings = {});

// Features of an ROI; `roll` and `pitch` (rad) are the robot's orientation relative to the
// motion frame (positive pitch = nose down), applied for the step hazard only.
TerrainFeatures ComputeTerrainFeatures(const Roi& roi, double roll, double pitch,
                                       const FeatureSettings& settings = {});

}  // namespace bblib::sim
