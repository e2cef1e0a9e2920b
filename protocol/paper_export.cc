#include "protocol/paper_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <tuple>

#include "core/canonical.h"
#include "protocol/yaml_tree.h"

namespace bblib {
namespace {

std::string Scalar(const std::string& text) { return protocol::YamlString(text); }

std::string Number(double value) { return std::isfinite(value) ? FormatNumber(value) : ".nan"; }

// The paper writes feature names with spaces: velocity_x -> velocity x.
std::string PaperName(const std::string& name) {
  std::string out = name;
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

void WriteParameters(const ParameterMap& parameters, std::string* out) {
  // Parameter paths sorted by segment, written as nested block maps.
  std::vector<std::pair<std::vector<std::string>, double>> entries;
  for (const auto& [path, value] : parameters) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', start)) {
      parts.push_back(path.substr(start, dot - start));
      start = dot + 1;
    }
    parts.push_back(path.substr(start));
    entries.emplace_back(std::move(parts), value);
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::string> open;
  for (const auto& [parts, value] : entries) {
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      *out += std::string(2 * (i + 1), ' ') + Scalar(parts[i]) + ":\n";
      open.push_back(parts[i]);
    }
    *out += std::string(2 * parts.size(), ' ') + Scalar(parts.back()) + ": " + Number(value) + "\n";
  }
}

void WriteEvaluation(const EvaluationRecord& e, const Schema& schema, std::string* out) {
  *out += "  - setup: " + Scalar(e.setup) + "\n";
  *out += "    evaluations: " + std::to_string(e.stats.n) + "\n";
  if (e.stats.failures > 0) *out += "    failures: " + std::to_string(e.stats.failures) + "\n";
  *out += "    state:\n";
  for (std::size_t i = 0; i < schema.state.size(); ++i) {
    if (!e.context.Has(i)) continue;
    *out += "      " + Scalar(PaperName(schema.state[i].name)) + ": " +
            Number(e.context.Value(schema, i)) + "\n";
  }
  *out += "    performance:\n";
  for (std::size_t i = 0; i < e.stats.features.size() && i < schema.performance.size(); ++i) {
    const FeatureStats& f = e.stats.features[i];
    if (f.empty()) continue;
    // std over the evaluations = sqrt(m2 / n) (SPEC section 2).
    *out += "      " + Scalar(PaperName(schema.performance[i].name)) + ": [" + Number(f.mean) +
            ", " + Number(f.Std()) + ", " + Scalar(schema.performance[i].unit);
    if (f.cycle_count > 0 && f.cycle_mean != 0) *out += ", " + Number(f.cycle_mean);
    *out += "]\n";
  }
}

}  // namespace

std::string EncodePaperYaml(const CaseBaseContent& content,
                            const std::vector<EvaluationRecord>& evaluations) {
  const Schema& schema = content.schema;
  std::string out = "# case base " + schema.name + " in the paper's YAML form (bblib export)\n";
  bool first = true;
  auto separator = [&]() {
    if (!first) out += "---\n";
    first = false;
  };
  std::vector<const Behavior*> behaviors;
  for (const auto& b : content.behaviors) {
    if (b.kind == BehaviorKind::kParameter) behaviors.push_back(&b);
  }
  std::sort(behaviors.begin(), behaviors.end(),
            [](const Behavior* a, const Behavior* b) { return a->name < b->name; });
  for (const Behavior* b : behaviors) {
    separator();
    out += "name: " + Scalar(b->name) + "\n";
    out += "type: parameter behavior\n";
    out += "parameters:\n";
    WriteParameters(b->parameters, &out);
  }
  std::vector<const ConfigurationSpec*> configurations;
  for (const auto& c : content.configurations) configurations.push_back(&c);
  std::sort(
      configurations.begin(), configurations.end(),
      [](const ConfigurationSpec* a, const ConfigurationSpec* b) { return a->name < b->name; });
  for (const ConfigurationSpec* c : configurations) {
    separator();
    out += "name: " + Scalar(c->name) + "\n";
    if (!c->topology.empty()) out += "topology: " + Scalar(c->topology) + "\n";
    out += "merge type: " + Scalar(c->merge_type) + "\n";
    out += "behaviors:\n";
    std::vector<std::pair<std::string, double>> weights = c->behaviors;
    std::sort(weights.begin(), weights.end());
    for (const auto& [name, weight] : weights) {
      out += "  " + Scalar(name) + ": " + Number(weight) + "\n";
    }
    std::vector<const EvaluationRecord*> mine;
    for (const auto& e : evaluations) {
      if (e.configuration == c->name) mine.push_back(&e);
    }
    std::sort(mine.begin(), mine.end(), [](const EvaluationRecord* a, const EvaluationRecord* b) {
      return std::tie(a->setup, a->context.bins) < std::tie(b->setup, b->context.bins);
    });
    if (mine.empty()) continue;
    out += "context evaluations:\n";
    for (const EvaluationRecord* e : mine) WriteEvaluation(*e, schema, &out);
  }
  return out;
}

}  // namespace bblib
