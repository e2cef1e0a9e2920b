#include "core/schema.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "core/canonical.h"

namespace bblib {

const char* PerformanceKindName(PerformanceKind kind) {
  return kind == PerformanceKind::kAction ? "action" : "meta";
}

const char* OptimumName(Optimum optimum) {
  switch (optimum) {
    case Optimum::kMin: return "min";
    case Optimum::kMax: return "max";
    case Optimum::kNone: return "";
  }
  return "";
}

int StateFeature::MaxBin() const {
  return static_cast<int>(std::floor((max - min) / step + 1e-9));
}

int StateFeature::Bin(double value) const {
  double index = std::floor((value - min) / step + 0.5);
  double top = MaxBin();
  if (!(index > 0)) return 0;  // also catches NaN
  if (index > top) return static_cast<int>(top);
  return static_cast<int>(index);
}

double StateFeature::BinCenter(int bin) const {
  // min + bin * step in decimal, so that a center prints as the number it is (0.04, not
  // 0.040000000000000036, which -0.3 + 17 * 0.02 gives in binary): with K = 10^d for the
  // fewest decimals d <= 15 such that min and step are the doubles nearest to decimals of d
  // places (round(min K) / K == min, the same for step: both divisions are correctly rounded),
  // the center is (round(min K) + bin round(step K)) / K, an exact integer over a power of ten
  // and so the double nearest that decimal. Otherwise (a step like 1/3), in binary.
  double scale = 1;
  for (int d = 0; d <= 15; ++d, scale *= 10) {
    const double rm = std::round(min * scale), rs = std::round(step * scale);
    if (rm / scale != min || rs / scale != step) continue;
    if (std::fabs(rm) + std::fabs(bin * rs) >= 0x1p53) break;  // not an exact integer
    return std::clamp((rm + bin * rs) / scale, min, max);
  }
  return std::clamp(min + bin * step, min, max);
}

double StateFeature::Normalize(double value) const {
  return std::clamp((value - min) / (max - min), 0.0, 1.0);
}

double PerformanceFeature::Normalize(double value) const {
  return std::clamp((value - min) / (max - min), 0.0, 1.0);
}

std::string NormalizeFeatureName(std::string_view name) {
  std::string out;
  for (char c : name) {
    if (c == ' ' || c == '_' || c == '-' || c == '\t') {
      if (!out.empty() && out.back() != '_') out.push_back('_');
    } else {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

namespace {

template <typename Feature>
int FindByName(const std::vector<Feature>& features, std::string_view name) {
  std::string key = NormalizeFeatureName(name);
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (NormalizeFeatureName(features[i].name) == key) return static_cast<int>(i);
    for (const auto& alias : features[i].aliases) {
      if (NormalizeFeatureName(alias) == key) return static_cast<int>(i);
    }
  }
  return -1;
}

Status CheckRange(double min, double max, const std::string& field) {
  if (!std::isfinite(min) || !std::isfinite(max)) {
    return Unprocessable("min and max must be finite numbers", field);
  }
  if (!(min < max)) {
    return Unprocessable("min (" + FormatNumber(min) + ") must be less than max (" +
                             FormatNumber(max) + ")",
                         field);
  }
  return Status::Ok();
}

// Registers a feature's name and aliases in `seen`; reports a clash with an earlier one.
Status Register(std::set<std::string>& seen, const std::string& name,
                const std::vector<std::string>& aliases, const std::string& field) {
  if (NormalizeFeatureName(name).empty()) return Unprocessable("a feature needs a name", field);
  std::vector<std::string> keys = {NormalizeFeatureName(name)};
  for (const auto& alias : aliases) {
    if (NormalizeFeatureName(alias).empty()) return Unprocessable("empty alias", field);
    keys.push_back(NormalizeFeatureName(alias));
  }
  for (const auto& key : keys) {
    if (!seen.insert(key).second) {
      return Unprocessable("feature name or alias '" + key + "' is used twice", field);
    }
  }
  return Status::Ok();
}

}  // namespace

int Schema::FindState(std::string_view key) const { return FindByName(state, key); }
int Schema::FindPerformance(std::string_view key) const {
  return FindByName(performance, key);
}
int Schema::FindParameter(std::string_view key) const {
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (parameters[i].name == key) return static_cast<int>(i);
  }
  return -1;
}

Status Schema::Validate() const {
  if (name.empty()) return Unprocessable("a case base needs a name", "/name");
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      return Unprocessable("case base names use letters, digits, '_', '-' and '.' only", "/name");
    }
  }
  if (state.empty()) return Unprocessable("a case base needs state features", "/state_features");
  if (performance.empty()) {
    return Unprocessable("a case base needs performance features", "/performance_features");
  }
  // State and performance features share one name space, so a name always means one feature.
  std::set<std::string> seen;
  for (std::size_t i = 0; i < state.size(); ++i) {
    const auto& f = state[i];
    std::string field = "/state_features/" + std::to_string(i);
    BBLIB_RETURN_IF_ERROR(Register(seen, f.name, f.aliases, field + "/name"));
    BBLIB_RETURN_IF_ERROR(CheckRange(f.min, f.max, field));
    if (!std::isfinite(f.step) || !(f.step > 0)) {
      return Unprocessable("step must be a finite number > 0", field + "/step");
    }
    if (f.MaxBin() > 1000000) {
      return Unprocessable("more than 1000000 bins: step too small for the range", field + "/step");
    }
    if (!std::isfinite(f.weight) || f.weight < 0) {
      return Unprocessable("weight must be a finite number >= 0", field + "/weight");
    }
  }
  for (std::size_t i = 0; i < performance.size(); ++i) {
    const auto& f = performance[i];
    std::string field = "/performance_features/" + std::to_string(i);
    BBLIB_RETURN_IF_ERROR(Register(seen, f.name, f.aliases, field + "/name"));
    BBLIB_RETURN_IF_ERROR(CheckRange(f.min, f.max, field));
    if (f.kind == PerformanceKind::kMeta && f.optimum == Optimum::kNone) {
      return Unprocessable("a meta feature needs an optimum (min or max)", field + "/optimum");
    }
    if (f.kind == PerformanceKind::kAction && f.optimum != Optimum::kNone) {
      return Unprocessable("an action feature has no optimum", field + "/optimum");
    }
  }
  std::set<std::string> parameter_names;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const auto& p = parameters[i];
    std::string field = "/parameters/" + std::to_string(i);
    if (p.name.empty() || p.name.front() == '.' || p.name.back() == '.' ||
        p.name.find("..") != std::string::npos) {
      return Unprocessable("a parameter needs a dotted path such as walking_speed.SpeedX",
                           field + "/name");
    }
    if (!parameter_names.insert(p.name).second) {
      return Unprocessable("parameter '" + p.name + "' is listed twice", field + "/name");
    }
    BBLIB_RETURN_IF_ERROR(CheckRange(p.min, p.max, field));
  }
  return Status::Ok();
}

namespace {

std::string Describe(const StateFeature& f) {
  return f.name + " [" + f.unit + "] " + FormatNumber(f.min) + ".." + FormatNumber(f.max) +
         " step " + FormatNumber(f.step) + " weight " + FormatNumber(f.weight);
}
std::string Describe(const PerformanceFeature& f) {
  std::string out = f.name + " [" + f.unit + "] " + FormatNumber(f.min) + ".." +
                    FormatNumber(f.max) + " " + PerformanceKindName(f.kind);
  if (f.optimum != Optimum::kNone) out += std::string(" optimum ") + OptimumName(f.optimum);
  return out;
}
std::string Describe(const ParameterRange& p) {
  return p.name + " [" + p.unit + "] " + FormatNumber(p.min) + ".." + FormatNumber(p.max);
}

template <typename Feature>
void Compare(const char* what, const std::vector<Feature>& a, const std::vector<Feature>& b,
             std::vector<std::string>& out) {
  std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (i >= a.size()) {
      out.push_back(std::string(what) + " " + std::to_string(i) + ": only in the other: " +
                    Describe(b[i]));
    } else if (i >= b.size()) {
      out.push_back(std::string(what) + " " + std::to_string(i) + ": only in this: " +
                    Describe(a[i]));
    } else if (!(a[i] == b[i])) {
      out.push_back(std::string(what) + " " + std::to_string(i) + ": " + Describe(a[i]) +
                    " vs " + Describe(b[i]));
    }
  }
}

}  // namespace

std::vector<std::string> Schema::Differences(const Schema& other) const {
  std::vector<std::string> out;
  if (name != other.name) out.push_back("name: " + name + " vs " + other.name);
  Compare("state feature", state, other.state, out);
  Compare("performance feature", performance, other.performance, out);
  Compare("parameter", parameters, other.parameters, out);
  return out;
}

Schema ReferenceHexapodSchema() {
  Schema s;
  s.name = "hexapod";
  s.state = {
      {"step_hazard", "m", -0.30, 0.30, 0.02, 1, {}},
      {"slope_x", "deg", -40, 40, 5, 1, {}},
      {"slope_y", "deg", -40, 40, 5, 1, {}},
      {"roughness", "1", 0, 1, 0.1, 1, {}},
  };
  using K = PerformanceKind;
  using O = Optimum;
  s.performance = {
      {"velocity_x", "mm/s", -200, 200, K::kAction, O::kNone, {}},
      {"velocity_y", "mm/s", -200, 200, K::kAction, O::kNone, {}},
      {"turn_rate", "deg/s", -20, 20, K::kAction, O::kNone, {}},
      {"body_height", "mm", 0, 500, K::kAction, O::kNone, {}},
      {"body_width", "mm", 0, 1200, K::kAction, O::kNone, {}},
      {"ssm", "mm", 0, 500, K::kMeta, O::kMax, {}},
      {"dsa", "deg", 0, 45, K::kMeta, O::kMax, {}},
      {"epd", "Wh/m", 0, 2, K::kMeta, O::kMin, {}},
      {"power", "W", 0, 400, K::kMeta, O::kMin, {"power consumption"}},
      {"body_vibration", "deg/s", 0, 60, K::kMeta, O::kMin, {}},
  };
  s.parameters = {
      {"walking_speed.SpeedX", "mm/s", 0, 200},
      {"walking_speed.LengthFactor", "1", 0, 1},
      {"walking_speed.LiftTime", "ms", 50, 2000},
      {"walking_speed.ShiftTime", "ms", 200, 4000},
      {"walking_speed.TouchdownTime", "ms", 50, 2000},
      {"walking_speed.PhaseShift", "1", 0, 1},
      {"walking_speed.SwingAmplitude", "mm", 20, 200},
      {"posture.BodyHeight", "m", 0.10, 0.40},
      {"posture.BodyShiftX", "m", -0.15, 0.15},
      {"posture.BodyLean", "deg", -20, 20},
      {"posture.LegWidth", "m", 0.25, 0.60},
  };
  return s;
}

}  // namespace bblib
