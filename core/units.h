// Units of feature values and the exact conversions between them (mm and m, deg, ° and rad,
// W and kW, Wh/m ...). A value in `from` is `value * factor + 0` in `to`: all conversions bblib
// accepts are linear without offset. Thread-safe (pure functions).
#pragma once

#include <optional>
#include <string_view>

namespace bblib {

// The factor that turns a value in unit `from` into unit `to`, or nullopt when the two units are
// not the same quantity (or one is unknown and they are not spelled the same).
std::optional<double> UnitFactor(std::string_view from, std::string_view to);

}  // namespace bblib
