#include "query/answer_table.h"

#include <cstdio>
#include <string>

namespace bblib::query {
namespace {

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

std::string Pad(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

std::string ContextText(const std::vector<int>& bins, const Schema& schema) {
  std::string out;
  for (std::size_t f = 0; f < schema.state.size() && f < bins.size(); ++f) {
    if (bins[f] < 0) continue;
    if (!out.empty()) out += " ";
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%g", schema.state[f].BinCenter(bins[f]));
    out += schema.state[f].name + "=" + buffer;
  }
  return out;
}

}  // namespace

std::string RenderAnswerTable(const Answer& answer, const Schema& schema) {
  std::string out;
  if (!answer.choice) {
    out += "no choice: " + answer.reason + "\n";
  } else {
    const Choice& choice = *answer.choice;
    out += "choice: " + (choice.configuration ? *choice.configuration : std::string("(average)")) +
           "  similarity " + Fixed(answer.similarity, 4) + "\n";
    if (!choice.topology.empty()) out += "  topology: " + choice.topology + "\n";
    for (const auto& [name, weight] : choice.behaviors) {
      out += "  behavior: " + name + " (weight " + Fixed(weight, 3) + ")\n";
    }
    for (const auto& [name, weight] : choice.derived_from) {
      out += "  derived from: " + name + " (weight " + Fixed(weight, 3) + ")\n";
    }
    for (const auto& [path, value] : choice.parameters) {
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "%g", value);
      out += "  " + Pad(path, 34) + buffer + "\n";
    }
  }

  if (!answer.candidates.empty()) {
    out += "\n#  " + Pad("configuration", 28) + "sim     state   task    setup   n      fail  context\n";
    for (std::size_t i = 0; i < answer.candidates.size(); ++i) {
      const Candidate& c = answer.candidates[i];
      out += Pad(std::to_string(i + 1), 3) + Pad(c.configuration, 28) +
             Pad(Fixed(c.similarity, 4), 8) + Pad(Fixed(c.state_similarity, 4), 8) +
             Pad(Fixed(c.task_similarity, 4), 8) + Pad(c.evaluation.setup, 8) +
             Pad(std::to_string(c.evaluation.n), 7) +
             Pad(std::to_string(c.evaluation.failures), 6) +
             ContextText(c.evaluation.context, schema) + "\n";
    }
  }
  for (const Rejection& r : answer.rejected) {
    out += "rejected: " + r.configuration + " (sim " + Fixed(r.similarity, 4) + "): " + r.reason +
           "\n";
  }
  if (!answer.predicted.empty()) {
    out += "\npredicted " + Pad("feature", 18) + Pad("mean", 12) + Pad("std", 12) +
           Pad("cycle std", 12) + "unit\n";
    for (const Prediction& p : answer.predicted) {
      out += "          " + Pad(schema.performance[p.feature].name, 18) + Pad(Fixed(p.mean, 4), 12) +
             Pad(Fixed(p.std, 4), 12) + Pad(Fixed(p.cycle_std, 4), 12) + p.unit + "\n";
    }
  }
  if (!answer.explain_state.empty() || !answer.explain_task.empty()) {
    out += "\nexplain   " + Pad("feature", 18) + Pad("weight", 10) + Pad("sq. error", 12) +
           "contribution\n";
    for (const ExplainTerm& t : answer.explain_state) {
      out += "  state   " + Pad(schema.state[t.feature].name, 18) + Pad(Fixed(t.weight, 3), 10) +
             Pad(Fixed(t.squared_error, 6), 12) + Fixed(t.contribution, 6) + "\n";
    }
    for (const ExplainTerm& t : answer.explain_task) {
      out += "  task    " + Pad(schema.performance[t.feature].name, 18) +
             Pad(Fixed(t.weight, 3), 10) + Pad(Fixed(t.squared_error, 6), 12) +
             Fixed(t.contribution, 6) + "\n";
    }
  }
  return out;
}

}  // namespace bblib::query
