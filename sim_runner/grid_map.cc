#include "sim_runner/grid_map.h"

#include <cmath>
#include <numbers>

namespace bblib::sim {
namespace {

// SplitMix64 (Steele, Lea and Flood 2014): a well-mixed 64-bit hash of the cell and seed.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double Unit(std::uint64_t x) { return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53; }

}  // namespace

GridMap::GridMap(HeightFunction height, double cell_size, double noise_std, std::uint64_t seed)
    : height_(std::move(height)), cell_(cell_size), noise_(noise_std), seed_(seed) {}

double GridMap::At(double x, double y) {
  return Cell(static_cast<std::int64_t>(std::floor(x / cell_)),
              static_cast<std::int64_t>(std::floor(y / cell_)));
}

double GridMap::Cell(std::int64_t ix, std::int64_t iy) {
  const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 32) ^
                            (static_cast<std::uint64_t>(iy) & 0xffffffffULL);
  if (auto it = cells_.find(key); it != cells_.end()) return it->second;
  // Mean of 2 x 2 samples at the quarter points of the cell.
  double sum = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      sum += height_((static_cast<double>(ix) + 0.25 + 0.5 * a) * cell_,
                     (static_cast<double>(iy) + 0.25 + 0.5 * b) * cell_);
  double h = sum / 4;
  if (noise_ > 0) {
    // Box-Muller from two hashed uniforms.
    const std::uint64_t r = Mix(key ^ Mix(seed_));
    const double u1 = Unit(r), u2 = Unit(Mix(r));
    h += noise_ * std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
  cells_.emplace(key, h);
  return h;
}

}  // namespace bblib::sim
