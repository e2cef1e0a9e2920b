#include "protocol/graph_ranges.h"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "graph/interval_analysis.h"
#include "protocol/yaml_tree.h"

namespace bblib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kSuffix = "#ranges";

// One declared range: a list [lo, hi] of numbers (+-inf allowed), lo <= hi.
Result<Interval> DecodeRange(const protocol::Json& value, const std::string& field) {
  if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number()) {
    return InvalidArgument("a declared range is a list [lo, hi] of two numbers", field);
  }
  double lo = value[0].get<double>();
  double hi = value[1].get<double>();
  if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
    return Unprocessable("a declared range needs lo <= hi (no NaN)", field);
  }
  return Interval::Of(lo, hi);
}

Status DecodeSide(const protocol::Json& ranges, const char* side,
                  std::map<std::string, Interval>* out) {
  auto it = ranges.find(side);
  if (it == ranges.end()) return Status::Ok();
  std::string field = std::string("/ranges/") + side;
  if (!it->is_object()) return InvalidArgument("a map from node name to [lo, hi]", field);
  for (const auto& [name, value] : it->items()) {
    BBLIB_ASSIGN_OR_RETURN(Interval range, DecodeRange(value, protocol::Pointer(field, name)));
    (*out)[name] = range;
  }
  return Status::Ok();
}

// Splits "inputs.<node>.lo" into side, node and end.
bool SplitPath(const std::string& path, std::string* side, std::string* node, std::string* end) {
  std::size_t first = path.find('.');
  std::size_t last = path.rfind('.');
  if (first == std::string::npos || last <= first) return false;
  *side = path.substr(0, first);
  *node = path.substr(first + 1, last - first - 1);
  *end = path.substr(last + 1);
  return (*side == "inputs" || *side == "outputs") && (*end == "lo" || *end == "hi") &&
         !node->empty();
}

const Behavior* FindGraph(const CaseBaseContent& content, const std::string& name) {
  for (const auto& b : content.behaviors) {
    if (b.kind == BehaviorKind::kGraph && b.name == name) return &b;
  }
  return nullptr;
}

}  // namespace

std::string RangesBehaviorName(const std::string& graph_name) { return graph_name + kSuffix; }

Result<DeclaredRanges> ParseDeclaredRanges(std::string_view bagel_text, const std::string& label) {
  BBLIB_ASSIGN_OR_RETURN(std::vector<YAML::Node> documents,
                         protocol::LoadYamlDocuments(bagel_text, label));
  DeclaredRanges out;
  if (documents.empty()) return out;
  BBLIB_ASSIGN_OR_RETURN(protocol::Json tree,
                         protocol::YamlToJson(documents[0], label, bagel_text.size() + 1000));
  if (!tree.is_object()) return out;
  auto ranges = tree.find("ranges");
  if (ranges == tree.end()) return out;
  Status status = ranges->is_object()
                      ? Status::Ok()
                      : InvalidArgument("`ranges` is a map with `inputs` and `outputs`", "/ranges");
  if (status.ok()) status = DecodeSide(*ranges, "inputs", &out.inputs);
  if (status.ok()) status = DecodeSide(*ranges, "outputs", &out.outputs);
  if (!status.ok()) {
    std::string field;
    if (auto f = status.details().find("field"); f != status.details().end()) field = f->second;
    Status located = status.With("file", label);
    int line = protocol::YamlLineOf(documents[0], field);
    return line > 0 ? located.With("line", std::to_string(line)) : located;
  }
  return out;
}

Result<Behavior> RangesBehavior(const std::string& graph_name, const DeclaredRanges& ranges) {
  Behavior b;
  b.name = RangesBehaviorName(graph_name);
  b.kind = BehaviorKind::kParameter;
  auto add = [&b](const char* side, const std::map<std::string, Interval>& m) {
    for (const auto& [node, r] : m) {
      std::string base = std::string(side) + "." + node;
      if (std::isfinite(r.lo)) b.parameters[base + ".lo"] = r.lo;
      if (std::isfinite(r.hi)) b.parameters[base + ".hi"] = r.hi;
    }
  };
  add("inputs", ranges.inputs);
  add("outputs", ranges.outputs);
  if (b.parameters.empty()) {
    return Unprocessable("declared ranges of '" + graph_name + "' have no finite end", "/ranges");
  }
  BBLIB_RETURN_IF_ERROR(b.Validate().Prefixed("declared ranges of '" + graph_name + "'"));
  return b;
}

Result<DeclaredRanges> RangesFromBehavior(const Behavior& companion) {
  DeclaredRanges out;
  if (companion.kind != BehaviorKind::kParameter) {
    return Unprocessable("'" + companion.name + "' is not a parameter behavior");
  }
  for (const auto& [path, value] : companion.parameters) {
    std::string side, node, end;
    if (!SplitPath(path, &side, &node, &end)) {
      return Unprocessable("'" + companion.name + "': '" + path +
                               "' is not inputs.<node>.lo|hi or outputs.<node>.lo|hi",
                           "/parameters/" + path);
    }
    auto& map = side == "inputs" ? out.inputs : out.outputs;
    auto [it, fresh] = map.emplace(node, Interval::Of(-kInf, kInf));
    (void)fresh;
    (end == "lo" ? it->second.lo : it->second.hi) = value;
  }
  for (const auto* m : {&out.inputs, &out.outputs}) {
    for (const auto& [node, r] : *m) {
      if (r.lo > r.hi) {
        return Unprocessable("'" + companion.name + "': the range of '" + node + "' has lo > hi");
      }
    }
  }
  return out;
}

Status CheckDeclaredRanges(const CaseBaseContent& content, const std::string& label) {
  GraphLookup lookup = [&content](const std::string& name) -> Result<Graph> {
    const Behavior* g = FindGraph(content, name);
    if (g == nullptr) {
      return NotFound("subgraph '" + name + "' is not in the import (needed for the range check)");
    }
    return g->graph;
  };
  for (const auto& companion : content.behaviors) {
    const std::string& name = companion.name;
    if (name.size() <= std::char_traits<char>::length(kSuffix) ||
        !name.ends_with(kSuffix)) {
      continue;
    }
    std::string graph_name = name.substr(0, name.size() - std::char_traits<char>::length(kSuffix));
    const Behavior* graph = FindGraph(content, graph_name);
    if (graph == nullptr) continue;  // the graph is not imported here: nothing to check
    auto fail = [&](Status s) {
      return s.With("behavior", graph_name).With("file", label);
    };
    auto ranges = RangesFromBehavior(companion);
    if (!ranges.ok()) return fail(ranges.status());
    for (const auto& [node, r] : ranges->outputs) {
      bool found = false;
      for (const auto& n : graph->graph.nodes) found |= n.type == "OUTPUT" && n.name == node;
      if (!found) {
        return fail(Unprocessable("graph '" + graph_name + "' declares a range for '" + node +
                                  "', which is not one of its OUTPUT nodes")
                        .With("output", node));
      }
    }
    auto report = CheckGraph(graph->graph, ranges->inputs, lookup);
    if (!report.ok()) return fail(report.status().Prefixed("graph '" + graph_name + "'"));
    Status verdict = GraphCheckStatus(*report, ranges->outputs);
    if (!verdict.ok()) {
      return fail(verdict.Prefixed("graph '" + graph_name + "' on its declared input ranges"));
    }
  }
  return Status::Ok();
}

}  // namespace bblib
