#include "answer_matchers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bblib::testing {
namespace {

constexpr double kTolerance = 1e-5;

// The oracle's ranked entries that cannot be told apart from the one named `name`.
bool InTieGroup(const OracleResult& oracle, const std::string& expected, const std::string& got) {
  const auto& ranked = oracle.ranked;
  for (std::size_t p = 0; p < ranked.size(); ++p) {
    if (ranked[p].configuration != expected) continue;
    for (std::size_t r = p; r < ranked.size() && (r == p || Ambiguous(ranked[r - 1], ranked[r])); ++r) {
      if (ranked[r].configuration == got) return true;
    }
    for (std::size_t r = p; r > 0 && Ambiguous(ranked[r - 1], ranked[r]); --r) {
      if (ranked[r - 1].configuration == got) return true;
    }
  }
  return false;
}

}  // namespace

bool ExpectSameAnswer(const Answer& engine, const OracleResult& oracle, const std::string& label) {
  const Answer& want = oracle.answer;
  bool same = true;
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) {
      ADD_FAILURE() << label << ": " << what;
      same = false;
    }
  };
  check(engine.candidates.size() == want.candidates.size(),
        "candidate count " + std::to_string(engine.candidates.size()) + " vs " +
            std::to_string(want.candidates.size()));
  bool tied = false;
  for (std::size_t i = 0; i < engine.candidates.size() && i < want.candidates.size(); ++i) {
    const Candidate& a = engine.candidates[i];
    const Candidate& b = want.candidates[i];
    std::string at = "candidate " + std::to_string(i) + " ";
    check(std::fabs(a.similarity - b.similarity) < kTolerance, at + "similarity");
    check(std::fabs(a.state_similarity - b.state_similarity) < kTolerance, at + "state similarity");
    check(std::fabs(a.task_similarity - b.task_similarity) < kTolerance, at + "task similarity");
    if (a.configuration != b.configuration) {
      tied = true;
      check(InTieGroup(oracle, b.configuration, a.configuration),
            at + a.configuration + " instead of " + b.configuration);
      continue;
    }
    check(a.evaluation.context == b.evaluation.context, at + "e_max context");
    check(a.evaluation.setup == b.evaluation.setup, at + "e_max setup");
    check(a.evaluation.n == b.evaluation.n && a.evaluation.failures == b.evaluation.failures,
          at + "e_max counts");
  }
  check(engine.rejected.size() == want.rejected.size(), "rejected count");
  for (std::size_t i = 0; !tied && i < engine.rejected.size() && i < want.rejected.size(); ++i) {
    check(engine.rejected[i].configuration == want.rejected[i].configuration, "rejected name");
    check(engine.rejected[i].reason == want.rejected[i].reason, "rejected reason");
    check(std::fabs(engine.rejected[i].similarity - want.rejected[i].similarity) < kTolerance,
          "rejected similarity");
  }
  check(engine.choice.has_value() == want.choice.has_value(), "choice presence");
  if (tied || !engine.choice || !want.choice) return same;

  const Choice& a = *engine.choice;
  const Choice& b = *want.choice;
  check(a.configuration == b.configuration, "choice configuration");
  check(a.topology == b.topology, "choice topology");
  check(a.behaviors == b.behaviors, "choice behaviors");
  check(a.parameters.size() == b.parameters.size(), "choice parameter count");
  for (const auto& [path, value] : b.parameters) {
    auto it = a.parameters.find(path);
    check(it != a.parameters.end() && std::fabs(it->second - value) <= 1e-9 * (1 + std::fabs(value)),
          "choice parameter " + path);
  }
  check(a.derived_from.size() == b.derived_from.size(), "derived_from count");
  for (std::size_t i = 0; i < a.derived_from.size() && i < b.derived_from.size(); ++i) {
    check(a.derived_from[i].first == b.derived_from[i].first, "derived_from name");
    check(std::fabs(a.derived_from[i].second - b.derived_from[i].second) < kTolerance,
          "derived_from weight");
  }
  check(std::fabs(engine.similarity - want.similarity) < kTolerance, "similarity");
  check(engine.predicted.size() == want.predicted.size(), "predicted count");
  for (std::size_t i = 0; i < engine.predicted.size() && i < want.predicted.size(); ++i) {
    const Prediction& p = engine.predicted[i];
    const Prediction& r = want.predicted[i];
    check(p.feature == r.feature && p.mean == r.mean && p.unit == r.unit &&
              std::fabs(p.std - r.std) <= 1e-9 * (1 + r.std) && p.cycle_std == r.cycle_std,
          "predicted " + std::to_string(i));
  }
  auto terms = [&](const std::vector<ExplainTerm>& x, const std::vector<ExplainTerm>& y,
                   const std::string& what) {
    check(x.size() == y.size(), what + " count");
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
      check(x[i].feature == y[i].feature && x[i].weight == y[i].weight &&
                std::fabs(x[i].squared_error - y[i].squared_error) < kTolerance &&
                std::fabs(x[i].contribution - y[i].contribution) < kTolerance,
            what + " " + std::to_string(i));
    }
  };
  terms(engine.explain_state, want.explain_state, "explain state");
  terms(engine.explain_task, want.explain_task, "explain task");
  return same;
}

}  // namespace bblib::testing
