// Contributions to evaluations (SPEC section 2): experiences (one step cycle, keyed by the UUID
// of the library that first recorded it and the client's experience_id) and imported aggregates
// (keyed by the digest of the imported entry). Plain values, thread-compatible.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/context.h"
#include "core/schema.h"
#include "core/stats.h"
#include "core/status.h"

namespace bblib {

enum class Outcome { kOk, kFailure };
const char* OutcomeName(Outcome outcome);  // "ok", "failure"

inline constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();

struct PerformanceValue {
  double mean = kAbsent;  // the cycle mean; NaN: the contribution lacks the feature
  double std = kAbsent;   // the within-cycle std; NaN: not given (leaves the cycle std as is)
};

struct Experience {
  std::string experience_id;
  std::string origin;         // UUID of the first recording library; the store fills it if empty
  std::string configuration;  // configuration name
  std::string setup;          // "real", "sim", "sim:ode-v1", ...
  std::string source;         // operator or run name
  Outcome outcome = Outcome::kOk;
  std::vector<double> state;                    // raw values, schema order; NaN = absent
  std::vector<PerformanceValue> performance;    // schema order
  std::int64_t committed_at_ms = 0;             // commit time (ms since the epoch), set by the store

  // Ids, setup and source well-formed, values finite, vectors sized like the schema. With
  // `require_complete` (new experiences) every state and performance feature must be present;
  // imported ones may lack features added after they were recorded.
  Status Validate(const Schema& schema, bool require_complete) const;

  // SHA-256 over the content (configuration hash, setup, source, outcome, values by feature
  // name), excluding ids and commit time: equal digests mean a retry, others a conflict.
  std::string ContentDigest(const Schema& schema, const std::string& configuration_hash) const;

  // The evaluation contribution of this experience: n 1, failures 0/1, per feature 1 value.
  EvaluationStats ToStats() const;
};

struct Aggregate {
  std::string digest;         // contribution key: digest of the imported entry
  std::string configuration;  // configuration name
  std::string setup;
  std::string source;
  Context context;
  EvaluationStats stats;
  std::int64_t committed_at_ms = 0;

  Status Validate(const Schema& schema) const;
};

// Checks a setup string: `real`, `sim` or a refinement `base:detail` of letters, digits and
// `_-.:`, 1..100 bytes.
Status ValidateSetup(const std::string& setup, const std::string& field);
// True when setup `admitted` is `filter` or a refinement of it (`sim` admits `sim:ode-v1`).
bool SetupMatches(const std::string& filter, const std::string& admitted);

}  // namespace bblib
