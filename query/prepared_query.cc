#include "query/prepared_query.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/experience.h"

namespace bblib::query {
namespace {

bool Finite(double x) { return std::isfinite(x); }

}  // namespace

Status PrepareQueryInto(const QueryRequest& request, const Schema& schema,
                        const std::vector<std::string>& setups, PreparedQuery* out) {
  PreparedQuery& q = *out;
  // Every vector is emptied, not freed: a thread's PreparedQuery keeps its capacity from one
  // query to the next.
  q.request = &request;
  q.state_features.clear();
  q.state_targets.clear();
  q.state_weights.clear();
  q.state_weight_sum = 0;
  q.scan_targets.clear();
  q.scan_weights.clear();
  q.task_features.clear();
  q.task_targets.clear();
  q.task_weights.clear();
  q.task_weight_sum = 0;
  q.scan_task_targets.clear();
  q.scan_task_weights.clear();
  q.missing_error = 1;
  q.admitted.clear();
  q.is_real.clear();
  q.is_sim.clear();
  q.all_admitted = true;
  q.admitted_bits = 0;
  q.admitted_real_bits = 0;
  q.real_bits_exact = true;

  // A feature given twice: bit f of `seen` (features past 64 in `seen_more`).
  std::uint64_t seen = 0;
  std::vector<bool> seen_more;
  auto first_time = [&](std::size_t f, std::size_t count) {
    if (f < 64) {
      const bool was = (seen >> f) & 1;
      seen |= std::uint64_t{1} << f;
      return !was;
    }
    if (seen_more.empty()) seen_more.assign(count, false);
    const bool was = seen_more[f];
    seen_more[f] = true;
    return !was;
  };

  // State terms: normalized target clamp((v - min) / (max - min), 0, 1) (SPEC section 2).
  for (std::size_t i = 0; i < request.state.size(); ++i) {
    const StateTerm& term = request.state[i];
    if (term.feature >= schema.state.size()) {
      return InvalidArgument("state feature index out of range", "/state/" + std::to_string(i));
    }
    const StateFeature& feature = schema.state[term.feature];
    // The JSON pointer of the term, made only for an error.
    auto field = [&feature] { return "/state/" + feature.name; };
    if (!first_time(term.feature, schema.state.size())) {
      return Unprocessable("state feature given twice", field());
    }
    if (!Finite(term.value)) return InvalidArgument("values must be finite", field() + "/value");
    if (!Finite(term.weight)) {
      return InvalidArgument("weights must be finite", field() + "/weight");
    }
    if (term.weight < 0) return Unprocessable("weights must be >= 0", field() + "/weight");
    if (term.weight == 0) continue;
    q.state_features.push_back(term.feature);
    q.state_targets.push_back(feature.Normalize(term.value));
    q.state_weights.push_back(term.weight);
    q.state_weight_sum += term.weight;
  }
  for (std::size_t a = 0; a < q.state_features.size(); ++a) {
    q.scan_targets.push_back(static_cast<float>(q.state_targets[a]));
    q.scan_weights.push_back(static_cast<float>(q.state_weights[a] / q.state_weight_sum));
  }

  // Task terms: a meta feature without a value targets its optimum (1 for max, 0 for min).
  seen = 0;
  seen_more.clear();
  for (std::size_t i = 0; i < request.task.size(); ++i) {
    const TaskTerm& term = request.task[i];
    if (term.feature >= schema.performance.size()) {
      return InvalidArgument("task feature index out of range", "/task/" + std::to_string(i));
    }
    const PerformanceFeature& feature = schema.performance[term.feature];
    auto field = [&feature] { return "/task/" + feature.name; };
    if (!first_time(term.feature, schema.performance.size())) {
      return Unprocessable("task feature given twice", field());
    }
    if (term.value && !Finite(*term.value)) {
      return InvalidArgument("values must be finite", field() + "/value");
    }
    if (!Finite(term.weight)) {
      return InvalidArgument("weights must be finite", field() + "/weight");
    }
    if (term.weight < 0) return Unprocessable("weights must be >= 0", field() + "/weight");
    double target = 0;
    if (term.value) {
      target = feature.Normalize(*term.value);
    } else if (feature.kind == PerformanceKind::kMeta) {
      target = feature.optimum == Optimum::kMax ? 1.0 : 0.0;
    } else {
      return Unprocessable("action feature '" + feature.name + "' needs a value",
                           field() + "/value");
    }
    if (term.weight == 0) continue;
    q.task_features.push_back(term.feature);
    q.task_targets.push_back(target);
    q.task_weights.push_back(term.weight);
    q.task_weight_sum += term.weight;
  }

  for (std::size_t a = 0; a < q.task_features.size(); ++a) {
    q.scan_task_targets.push_back(static_cast<float>(q.task_targets[a]));
    q.scan_task_weights.push_back(static_cast<float>(q.task_weights[a] / q.task_weight_sum));
  }

  // Options.
  if (request.k < 1) return Unprocessable("k must be at least 1", "/k");
  if (!Finite(request.min_relative_similarity)) {
    return InvalidArgument("min_relative_similarity must be finite", "/min_relative_similarity");
  }
  if (request.min_relative_similarity < 0 || request.min_relative_similarity > 1) {
    return Unprocessable("min_relative_similarity must lie in [0, 1]", "/min_relative_similarity");
  }
  if (!Finite(request.max_failure_rate)) {
    return InvalidArgument("max_failure_rate must be finite", "/max_failure_rate");
  }
  if (request.max_failure_rate < 0 || request.max_failure_rate > 1) {
    return Unprocessable("max_failure_rate must lie in [0, 1]", "/max_failure_rate");
  }
  for (std::size_t i = 0; i < request.setups.size(); ++i) {
    if (request.setups[i].empty()) {
      return Unprocessable("a setup must not be empty", "/setups/" + std::to_string(i));
    }
  }
  q.missing_error = request.missing == MissingPolicy::kSafe ? 1.0 : 0.0;

  // Setups: `s` admits `s` and `s:*`.
  for (std::size_t id = 0; id < setups.size(); ++id) {
    bool admitted = request.setups.empty();
    for (const auto& filter : request.setups) admitted = admitted || SetupMatches(filter, setups[id]);
    q.admitted.push_back(admitted ? 1 : 0);
    q.is_real.push_back(SetupMatches("real", setups[id]) ? 1 : 0);
    q.is_sim.push_back(SetupMatches("sim", setups[id]) ? 1 : 0);
    if (admitted) q.admitted_bits |= std::uint64_t{1} << std::min<std::size_t>(id, 63);
    if (admitted && q.is_real.back() && id < 63) q.admitted_real_bits |= std::uint64_t{1} << id;
    if (id >= 63) q.real_bits_exact = false;
    q.all_admitted = q.all_admitted && admitted;
  }
  return Status::Ok();
}

Result<PreparedQuery> PrepareQuery(const QueryRequest& request, const Schema& schema,
                                   const std::vector<std::string>& setups) {
  PreparedQuery q;
  BBLIB_RETURN_IF_ERROR(PrepareQueryInto(request, schema, setups, &q));
  return q;
}

}  // namespace bblib::query
