// The robot's 2.5-D terrain map (paper section III): world-aligned cells of 8 cm, each the
// mean of 2 x 2 height samples inside the cell plus Gaussian sensor noise, filled lazily as
// the robot looks at them and then kept (a map, not a fresh scan). The noise of a cell depends
// only on the seed and the cell index, so a run is repeatable whatever order cells are seen in.
// Owns its cells; reads heights through the function it is given. Thread-compatible.
#pragma once

#include <cstdint>
#include <functional>
#include <unordered_map>

namespace bblib::sim {

class GridMap {
 public:
  using HeightFunction = std::function<double(double x, double y)>;

  GridMap(HeightFunction height, double cell_size = 0.08, double noise_std = 0.005,
          std::uint64_t seed = 0);

  // Height of the cell that contains (x, y).
  double At(double x, double y);
  double cell_size() const { return cell_; }
  std::size_t cells_seen() const { return cells_.size(); }

 private:
  double Cell(std::int64_t ix, std::int64_t iy);

  HeightFunction height_;
  double cell_;
  double noise_;
  std::uint64_t seed_;
  std::unordered_map<std::uint64_t, double> cells_;
};

}  // namespace bblib::sim
