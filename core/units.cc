#include "core/units.h"

#include <array>
#include <numbers>
#include <string>

namespace bblib {
namespace {

struct UnitInfo {
  std::string_view name;
  std::string_view quantity;
  double to_base;  // value * to_base is in the quantity's base unit
};

constexpr double kDeg = std::numbers::pi / 180.0;

// Spellings are compared exactly after trimming; "°" is the UTF-8 degree sign.
constexpr std::array<UnitInfo, 30> kUnits = {{
    {"m", "length", 1.0},
    {"mm", "length", 1e-3},
    {"cm", "length", 1e-2},
    {"km", "length", 1e3},
    {"m/s", "speed", 1.0},
    {"mm/s", "speed", 1e-3},
    {"cm/s", "speed", 1e-2},
    {"rad", "angle", 1.0},
    {"deg", "angle", kDeg},
    {"\xc2\xb0", "angle", kDeg},
    {"degree", "angle", kDeg},
    {"degrees", "angle", kDeg},
    {"rad/s", "angular_speed", 1.0},
    {"deg/s", "angular_speed", kDeg},
    {"\xc2\xb0/s", "angular_speed", kDeg},
    {"W", "power", 1.0},
    {"kW", "power", 1e3},
    {"mW", "power", 1e-3},
    {"Wh/m", "energy_per_distance", 1.0},
    {"kWh/m", "energy_per_distance", 1e3},
    {"J/m", "energy_per_distance", 1.0 / 3600.0},
    {"Wh/km", "energy_per_distance", 1e-3},
    {"s", "time", 1.0},
    {"ms", "time", 1e-3},
    {"kg", "mass", 1.0},
    {"g", "mass", 1e-3},
    {"1", "ratio", 1.0},
    {"", "ratio", 1.0},
    {"%", "ratio", 1e-2},
    {"N", "force", 1.0},
}};

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

const UnitInfo* Find(std::string_view name) {
  for (const auto& unit : kUnits) {
    if (unit.name == name) return &unit;
  }
  return nullptr;
}

}  // namespace

std::optional<double> UnitFactor(std::string_view from, std::string_view to) {
  from = Trim(from);
  to = Trim(to);
  if (from == to) return 1.0;
  const UnitInfo* a = Find(from);
  const UnitInfo* b = Find(to);
  if (a == nullptr || b == nullptr || a->quantity != b->quantity) return std::nullopt;
  if (a->to_base == b->to_base) return 1.0;
  return a->to_base / b->to_base;
}

}  // namespace bblib
