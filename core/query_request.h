// The query of SPEC section 4 and its answer, as plain values (std only): what protocol/
// decodes from and encodes to JSON, and what query/ (Retrieve) reads and writes. Features are
// referred to by their index in the schema (state or performance order); names appear only in
// the wire format. Every field has its SPEC default. Plain values, thread-compatible.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bblib {

enum class MissingPolicy { kSafe, kCurious };               // "safe", "curious"
enum class BallparkMethod { kBest, kRandom, kWeighted, kAverage };  // "best", ...

const char* MissingPolicyName(MissingPolicy policy);
const char* BallparkMethodName(BallparkMethod method);

// One queried state feature: its raw value (normalized by the schema) and its weight.
struct StateTerm {
  std::size_t feature = 0;  // index into Schema::state
  double value = 0;
  double weight = 1;        // the decoder fills the schema's default
};

// One task feature: a target value (required for action features; a meta feature without one
// targets its optimum) and its weight.
struct TaskTerm {
  std::size_t feature = 0;  // index into Schema::performance
  std::optional<double> value;
  double weight = 1;
};

struct QueryRequest {
  std::vector<StateTerm> state;       // features left out do not count
  std::vector<TaskTerm> task;
  std::vector<std::string> setups;    // empty: every setup; "sim" also admits "sim:*"
  bool prefer_real = true;
  int k = 5;
  double min_relative_similarity = 0;
  MissingPolicy missing = MissingPolicy::kSafe;
  bool criticize = true;
  double max_failure_rate = 0.2;
  BallparkMethod ballpark = BallparkMethod::kBest;
  std::uint64_t seed = 0;
};

// The evaluation e_max that stands for a configuration.
struct EvaluationSummary {
  std::vector<int> context;  // bins in schema state order, -1 where the context lacks one
  std::string setup;
  std::int64_t n = 0;
  std::int64_t failures = 0;
};

struct Candidate {
  std::string configuration;
  double similarity = 0;        // Sim = Sim^State * Sim^Task
  double state_similarity = 0;
  double task_similarity = 0;
  EvaluationSummary evaluation;
};

struct Rejection {
  std::string configuration;
  double similarity = 0;
  std::string reason;  // "failure rate 0.40 > 0.20"
};

// Predicted performance of one feature: the e_max statistics (std = sqrt(m2 / n)).
struct Prediction {
  std::size_t feature = 0;  // index into Schema::performance
  double mean = 0;
  double std = 0;
  double cycle_std = 0;
  std::string unit;
};

// One term of the choice's similarity: weight * (query - case)^2 / sum of weights, so that
// Sim^State = 1 - sum of the state contributions (likewise for the task).
struct ExplainTerm {
  std::size_t feature = 0;
  double weight = 0;
  double squared_error = 0;  // (query - case)^2 on normalized values, or the missing policy's
  double contribution = 0;
};

struct Choice {
  std::optional<std::string> configuration;  // nullopt for the `average` ballpark
  std::string topology;                       // empty: none
  std::string merge_type;
  std::vector<std::pair<std::string, double>> behaviors;  // name -> weight
  std::map<std::string, double> parameters;   // resolved (or averaged), by dotted path
  std::vector<std::pair<std::string, double>> derived_from;  // `average`: candidate -> weight
};

struct Answer {
  std::optional<Choice> choice;  // nullopt when no candidate survives; see `reason`
  double similarity = 0;
  std::vector<Prediction> predicted;
  std::vector<Candidate> candidates;
  std::vector<Rejection> rejected;
  std::vector<ExplainTerm> explain_state;
  std::vector<ExplainTerm> explain_task;
  std::string reason;  // why there is no choice (empty otherwise)
};

}  // namespace bblib
