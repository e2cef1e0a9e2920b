// A QueryRequest checked against a snapshot's schema and turned into what the scan and the
// exact phase need: the active features (weight > 0) with their normalized targets in double
// and in fp32 (weights divided by their sum), the missing-feature error, and the admitted setup
// ids. Internal to query/; a plain value.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/query_request.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib::query {

struct PreparedQuery {
  const QueryRequest* request = nullptr;

  // State terms with weight > 0: schema index, normalized target, weight.
  std::vector<std::size_t> state_features;
  std::vector<double> state_targets;
  std::vector<double> state_weights;
  double state_weight_sum = 0;
  std::vector<float> scan_targets;  // fp32 targets
  std::vector<float> scan_weights;  // fp32 weight / sum of weights

  // Task terms with weight > 0 (meta features without a value target their optimum).
  std::vector<std::size_t> task_features;
  std::vector<double> task_targets;
  std::vector<double> task_weights;
  double task_weight_sum = 0;
  std::vector<float> scan_task_targets;  // fp32 targets
  std::vector<float> scan_task_weights;  // fp32 weight / sum of weights

  double missing_error = 1;  // 1 for `safe`, 0 for `curious`

  // Per setup id of the snapshot: admitted by `setups`, of class real (`real`, `real:*`),
  // of class sim (`sim`, `sim:*`).
  std::vector<std::uint8_t> admitted, is_real, is_sim;
  bool all_admitted = true;
  std::uint64_t admitted_bits = 0;  // bit min(id, 63) of each admitted setup
  // Bit id of each admitted real setup, exact only while the snapshot has at most 63 setups
  // (then `real_bits_exact`); prefer_real's twin test reads it against Block::context_setups.
  std::uint64_t admitted_real_bits = 0;
  bool real_bits_exact = true;
};

// Checks the request (feature indices in range, finite values, weights >= 0, an action task
// feature has a value, each feature once, k >= 1, thresholds in range) and prepares it.
// kInvalidArgument for non-finite numbers and bad indices, kUnprocessable for the rest; the
// "field" detail is a JSON pointer into the query body (by feature name).
Result<PreparedQuery> PrepareQuery(const QueryRequest& request, const Schema& schema,
                                   const std::vector<std::string>& setups);
// The same into `*out`, whose vectors are emptied and refilled (their capacity kept: a querying
// thread's PreparedQuery costs no allocation after its first queries). On failure `*out` is
// left partly filled and must not be used.
Status PrepareQueryInto(const QueryRequest& request, const Schema& schema,
                        const std::vector<std::string>& setups, PreparedQuery* out);

}  // namespace bblib::query
