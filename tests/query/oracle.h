// A brute-force oracle for the query (SPEC section 4), written from the SPEC and the choices
// documented in docs/query.md, independently of query/: every evaluation and every
// configuration is evaluated in long double, with no snapshot, no scan and no pruning.
#pragma once

#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/evaluation.h"
#include "core/query_request.h"
#include "core/schema.h"

namespace bblib::testing {

struct OracleEntry {
  std::string configuration;
  long double similarity = 0, state_similarity = 0, task_similarity = 0;
  bool rejected = false;
  std::size_t e_max = 0;  // index into the evaluations
};

struct OracleResult {
  std::vector<OracleEntry> ranked;  // every configuration with an admitted evaluation
  Answer answer;
};

OracleResult OracleRetrieve(const Schema& schema,
                            const std::vector<ConfigurationSpec>& configurations,
                            const std::vector<Behavior>& behaviors,
                            const std::vector<EvaluationRecord>& evaluations,
                            const QueryRequest& request);

// Two entries the SPEC's order cannot separate beyond rounding (Sim within 1e-9 and Sim^State
// equal up to 1e-12): the engine may put either first.
bool Ambiguous(const OracleEntry& a, const OracleEntry& b);

}  // namespace bblib::testing
