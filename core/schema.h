// The feature schema of a case base (SPEC section 2): state features with range and
// discretization step, performance features with kind and optimum, and parameter ranges.
// A Schema is a plain value; Validate() reports the first problem with the field it concerns.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace bblib {

enum class PerformanceKind { kAction, kMeta };
enum class Optimum { kNone, kMin, kMax };

const char* PerformanceKindName(PerformanceKind kind);
const char* OptimumName(Optimum optimum);

struct StateFeature {
  std::string name;
  std::string unit;
  double min = 0;
  double max = 1;
  double step = 0.1;
  double weight = 1;
  std::vector<std::string> aliases;

  // Number of bins minus one: N = floor((max - min) / step + 1e-9); bins are 0..N.
  int MaxBin() const;
  // Bin index floor((v - min) / step + 0.5) in double precision, clamped to [0, N].
  int Bin(double value) const;
  // Reference value of a bin: min + index * step, clamped to [min, max], computed in decimal
  // when min and step have at most 15 decimals (so 0.04, not 0.040000000000000036).
  double BinCenter(int bin) const;
  // clamp((v - min) / (max - min), 0, 1).
  double Normalize(double value) const;

  bool operator==(const StateFeature&) const = default;
};

struct PerformanceFeature {
  std::string name;
  std::string unit;
  double min = 0;
  double max = 1;
  PerformanceKind kind = PerformanceKind::kAction;
  Optimum optimum = Optimum::kNone;  // meta features only
  std::vector<std::string> aliases;

  double Normalize(double value) const;

  bool operator==(const PerformanceFeature&) const = default;
};

struct ParameterRange {
  std::string name;  // dotted path, such as walking_speed.SpeedX
  std::string unit;
  double min = 0;
  double max = 1;

  bool operator==(const ParameterRange&) const = default;
};

struct Schema {
  std::string name;
  std::vector<StateFeature> state;
  std::vector<PerformanceFeature> performance;
  std::vector<ParameterRange> parameters;

  // Checks names (non-empty, unique after normalization, aliases included), ranges
  // (finite, min < max), steps (> 0), weights (finite, >= 0), kinds and optima (meta features
  // need one, action features have none). The error's "field" names the offending entry.
  Status Validate() const;

  // Index of the feature whose normalized name or alias equals NormalizeFeatureName(name), or -1.
  int FindState(std::string_view name) const;
  int FindPerformance(std::string_view name) const;
  int FindParameter(std::string_view name) const;

  // A readable list of the differences between two schemas (empty when equal).
  std::vector<std::string> Differences(const Schema& other) const;

  bool operator==(const Schema&) const = default;
};

// Lower case, spaces, hyphens and underscores folded to '_', trimmed: "Velocity X" = "velocity_x".
std::string NormalizeFeatureName(std::string_view name);

// The reference case base `hexapod` of SPEC section 3.
Schema ReferenceHexapodSchema();

}  // namespace bblib
