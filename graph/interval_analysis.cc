#include "graph/interval_analysis.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <set>

#include "graph/merge.h"

namespace bblib {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Plain hulls for this many passes, then bounds that still grow jump to +-inf (widening).
constexpr int kWidenAfter = 8;

using Values = std::vector<std::vector<Interval>>;  // per node, per output port

struct Analysis {
  Values values;
  std::vector<Singularity> singularities;
  std::vector<std::string> widened;
  int iterations = 1;
};

// Edges of one source port and step carry one value (see WeightedInterval::source).
std::int64_t SourceKey(const PlanEdge& edge) {
  return ((static_cast<std::int64_t>(edge.from) << 20) + edge.from_output) * 2 +
         (edge.recurrent ? 1 : 0);
}

void AddSingularity(const PlanNode& node, const std::string& prefix, SingularityKind kind,
                    const std::string& message, std::vector<Singularity>* out) {
  std::string name = prefix + node.name;
  for (const auto& s : *out) {
    if (s.node == name && s.kind == kind) return;  // one per node and kind
  }
  out->push_back({name, node.id, node.type, kind, message});
}

Analysis Analyze(const GraphPlan& plan, const std::vector<std::optional<Interval>>& external,
                 const std::string& prefix);

// One pass in evaluation order; recurrent edges read `previous`. Singularities go to `notes`
// when it is not null.
void Pass(const GraphPlan& plan, const std::vector<std::optional<Interval>>& external,
          const Values& previous, const std::string& prefix, Values* values,
          std::vector<Singularity>* notes, std::vector<std::string>* widened) {
  std::vector<Singularity> scratch;
  std::vector<Singularity>* found = notes != nullptr ? notes : &scratch;
  for (std::size_t index : plan.order) {
    const PlanNode& node = plan.nodes[index];
    std::vector<Interval> ports;
    bool ports_nan = false;
    bool ports_infinite = false;
    for (const PlanPort& port : node.ports) {
      std::vector<WeightedInterval> arriving;
      bool arriving_nan = false;
      bool arriving_infinite = false;
      for (const auto& edge : port.edges) {
        const Values& source = edge.recurrent ? previous : *values;
        const Interval& v = source[edge.from][static_cast<std::size_t>(edge.from_output)];
        arriving.push_back({v, edge.weight, SourceKey(edge)});
        arriving_nan = arriving_nan || v.nan;
        arriving_infinite = arriving_infinite || v.infinite;
      }
      Interval default_value = Interval::Point(port.default_value);
      if (node.kind == NodeKind::kInput && external[index].has_value()) {
        default_value = *external[index];
      }
      Interval merged = MergeIntervals(port.merge, port.bias, default_value, arriving);
      std::string where = std::string(MergeTypeName(port.merge)) + " merge of input '" +
                          port.name + "' = " + merged.ToString();
      if (merged.nan && !arriving_nan && !default_value.nan) {
        AddSingularity(node, prefix, SingularityKind::kNaN, where + " (inf - inf or 0 * inf)",
                       found);
      }
      if (merged.infinite && !arriving_infinite && !default_value.infinite) {
        AddSingularity(node, prefix, SingularityKind::kInfinity, where + " (overflow)", found);
      }
      ports_nan = ports_nan || merged.nan;
      ports_infinite = ports_infinite || merged.infinite;
      ports.push_back(merged);
    }
    std::vector<Interval>& out = (*values)[index];
    if (node.kind == NodeKind::kInput && node.ports.empty()) {
      out.assign(out.size(), external[index].value_or(Interval::Point(0)));
    } else if (node.kind == NodeKind::kSubgraph) {
      std::vector<std::optional<Interval>> sub_external(node.subgraph->nodes.size());
      for (std::size_t p = 0; p < ports.size(); ++p) sub_external[node.subgraph_inputs[p]] = ports[p];
      Analysis sub = Analyze(*node.subgraph, sub_external, prefix + node.name + "/");
      for (std::size_t k = 0; k < node.subgraph_outputs.size(); ++k) {
        out[k] = sub.values[node.subgraph_outputs[k]][0];
      }
      for (const auto& s : sub.singularities) found->push_back(s);
      if (notes != nullptr) widened->insert(widened->end(), sub.widened.begin(), sub.widened.end());
    } else {
      std::vector<SingularityNote> local;
      Interval value = ApplyNodeInterval(node.kind, ports, &local);
      for (const auto& note : local) AddSingularity(node, prefix, note.kind, note.message, found);
      // NaN or infinity that no port carried and no named cause explains: sin(inf), overflow.
      if (local.empty() && value.nan && !ports_nan) {
        AddSingularity(node, prefix, SingularityKind::kNaN,
                       node.type + " of " + (ports.empty() ? "" : ports[0].ToString()) +
                           " may be NaN (an infinite argument)",
                       found);
      }
      if (local.empty() && value.infinite && !ports_infinite) {
        AddSingularity(node, prefix, SingularityKind::kInfinity,
                       node.type + " may overflow to infinity: " + value.ToString(), found);
      }
      out.assign(out.size(), value);
    }
  }
}

Analysis Analyze(const GraphPlan& plan, const std::vector<std::optional<Interval>>& external,
                 const std::string& prefix) {
  Analysis result;
  Values previous(plan.nodes.size());
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    previous[i].assign(plan.nodes[i].output_count, Interval::Point(0));  // the state before step 1
  }
  // The state: the source ports of recurrent edges.
  std::set<std::pair<std::size_t, std::size_t>> state;
  for (const auto& node : plan.nodes) {
    for (const auto& port : node.ports) {
      for (const auto& edge : port.edges) {
        if (edge.recurrent) state.insert({edge.from, static_cast<std::size_t>(edge.from_output)});
      }
    }
  }
  const bool recurrent = !state.empty();
  result.values = previous;
  std::set<std::string> widened;
  std::vector<std::string> unused;
  // Fixed point of the recurrent state: previous = hull(previous, this pass), until stable.
  for (int iteration = 1; recurrent; ++iteration) {
    Pass(plan, external, previous, prefix, &result.values, nullptr, &unused);
    Values next = previous;
    bool changed = false;
    for (const auto& [i, k] : state) {
      {
        Interval grown = Hull(previous[i][k], result.values[i][k]);
        if (grown == previous[i][k]) continue;
        changed = true;
        if (iteration > kWidenAfter) {
          if (grown.lo < previous[i][k].lo) grown.lo = -kInf;
          if (grown.hi > previous[i][k].hi) grown.hi = kInf;
          grown.infinite = grown.infinite || !grown.Bounded();
          widened.insert(prefix + plan.nodes[i].name);
        }
        next[i][k] = grown;
      }
    }
    result.iterations = iteration;
    if (!changed) break;
    previous = std::move(next);
  }
  Pass(plan, external, previous, prefix, &result.values, &result.singularities, &result.widened);
  result.widened.insert(result.widened.end(), widened.begin(), widened.end());
  return result;
}

}  // namespace

Result<GraphCheckReport> CheckGraph(const Graph& graph,
                                    const std::map<std::string, Interval>& input_ranges,
                                    const GraphLookup& lookup) {
  auto built = BuildGraphPlan(graph, lookup);
  if (!built.ok()) return built.status();
  const GraphPlan& plan = *built.value();
  GraphCheckReport report;
  std::vector<std::optional<Interval>> external(plan.nodes.size());
  for (const auto& [name, range] : input_ranges) {
    std::int64_t at = plan.FindByName(name);
    if (at < 0 || plan.nodes[static_cast<std::size_t>(at)].kind != NodeKind::kInput) {
      return Unprocessable("the graph has no INPUT node '" + name + "'", "/inputs/" + name);
    }
    if (std::isnan(range.lo) || std::isnan(range.hi) || range.lo > range.hi ||
        range.lo == kInf || range.hi == -kInf) {
      return InvalidArgument("the range of '" + name + "' needs lo <= hi, lo < inf, hi > -inf",
                             "/inputs/" + name);
    }
    external[static_cast<std::size_t>(at)] = range;
  }
  for (std::size_t i : plan.inputs) {
    if (!external[i].has_value()) {
      external[i] = Interval::Entire();
      report.unbounded_inputs.push_back(plan.nodes[i].name);
    }
    report.inputs.emplace_back(plan.nodes[i].name, *external[i]);
  }
  Analysis analysis = Analyze(plan, external, "");
  for (std::size_t i : plan.outputs) {
    report.outputs.emplace_back(plan.nodes[i].name, analysis.values[i][0]);
  }
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const PlanNode& node = plan.nodes[i];
    report.nodes.push_back({node.name, node.id, node.type, analysis.values[i][0]});
  }
  report.singularities = std::move(analysis.singularities);
  report.widened = std::move(analysis.widened);
  report.iterations = analysis.iterations;
  return report;
}

}  // namespace bblib
