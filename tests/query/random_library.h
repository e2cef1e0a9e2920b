// Random case-base content for the query tests: the reference schema (optionally with coarse
// steps, so that ties happen), parameter and graph behaviors, configurations and evaluations
// with several setups, twin contexts (for prefer_real), missing features and failures. Fixed
// seeds make every library reproducible.
#pragma once

#include <cstdint>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/evaluation.h"
#include "core/query_request.h"
#include "core/schema.h"

namespace bblib::testing {

struct RandomLibraryOptions {
  int configurations = 60;
  int max_evaluations_per_configuration = 5;
  bool coarse = false;         // few bins and few distinct means: many exact ties
  double missing_rate = 0.0;   // chance that a context or a mean lacks a feature
  double failure_rate = 0.15;  // mean failure probability
};

struct RandomLibrary {
  Schema schema;
  std::vector<Behavior> behaviors;
  std::vector<ConfigurationSpec> configurations;
  std::vector<EvaluationRecord> evaluations;
};

RandomLibrary MakeRandomLibrary(std::uint64_t seed, const RandomLibraryOptions& options);

// A random query over `schema` with every option drawn (weights, missing policy, setups,
// prefer_real, k, threshold, criticism, ballpark, seed).
QueryRequest MakeRandomQuery(std::uint64_t seed, const Schema& schema);

}  // namespace bblib::testing
