#include "graph/graph_plan.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

namespace bblib {
namespace {

const std::map<std::string, NodeKind>& KindsByType() {
  static const auto* kinds = new std::map<std::string, NodeKind>{
      {"INPUT", NodeKind::kInput},   {"OUTPUT", NodeKind::kOutput},
      {"PIPE", NodeKind::kPipe},     {"SUBGRAPH", NodeKind::kSubgraph},
      {"DIVIDE", NodeKind::kDivide}, {"SIN", NodeKind::kSin},
      {"ASIN", NodeKind::kAsin},     {"COS", NodeKind::kCos},
      {"TAN", NodeKind::kTan},       {"ACOS", NodeKind::kAcos},
      {"TANH", NodeKind::kTanh},     {"ABS", NodeKind::kAbs},
      {"SQRT", NodeKind::kSqrt},     {"FSIGMOID", NodeKind::kFsigmoid},
      {"ATAN2", NodeKind::kAtan2},   {"POW", NodeKind::kPow},
      {"MOD", NodeKind::kMod},       {">0", NodeKind::kGreaterThanZero},
      {"==0", NodeKind::kEqualToZero}};
  return *kinds;
}

std::string NodeField(std::size_t index) { return "/nodes/" + std::to_string(index); }

Result<std::shared_ptr<const GraphPlan>> Build(const Graph& input, const GraphLookup& lookup,
                                              std::set<std::string>* open_subgraphs) {
  Graph graph = input;
  graph.Canonicalize();
  BBLIB_RETURN_IF_ERROR(graph.Validate());
  auto plan = std::make_shared<GraphPlan>();
  std::map<std::int64_t, std::size_t> index_of;
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const GraphNode& node = graph.nodes[i];
    index_of[node.id] = i;
    PlanNode compiled;
    compiled.id = node.id;
    compiled.name = node.name;
    compiled.type = node.type;
    compiled.kind = KindsByType().at(node.type);  // Validate checked the type
    for (const auto& port : node.inputs) {
      compiled.ports.push_back({port.name, port.merge, port.bias, port.default_value, {}});
    }
    compiled.outputs = node.outputs;
    compiled.output_count = std::max<std::size_t>(1, node.outputs.size());
    // Arity: INPUT takes at most one port (its range or value is merged as the default).
    int arity = NodeArity(compiled.kind);
    std::size_t ports = node.inputs.size();
    if (compiled.kind == NodeKind::kInput ? ports > 1
                                          : (arity >= 0 && ports != static_cast<std::size_t>(arity))) {
      return Unprocessable("a " + node.type + " node takes " +
                               (compiled.kind == NodeKind::kInput ? std::string("at most 1")
                                                                  : std::to_string(arity)) +
                               " input port(s); '" + node.name + "' has " +
                               std::to_string(ports),
                           NodeField(i) + "/inputs");
    }
    if (compiled.kind == NodeKind::kSubgraph) {
      if (!lookup) {
        return FailedPrecondition("SUBGRAPH node '" + node.name + "' needs graph '" +
                                  node.subgraph + "', and no graph lookup was given");
      }
      if (!open_subgraphs->insert(node.subgraph).second) {
        return Unprocessable("graph '" + node.subgraph + "' contains itself (through '" +
                                 node.name + "')",
                             NodeField(i) + "/subgraph");
      }
      Result<Graph> sub = lookup(node.subgraph);
      if (!sub.ok()) return sub.status().Prefixed("SUBGRAPH node '" + node.name + "'");
      auto sub_plan = Build(sub.value(), lookup, open_subgraphs);
      open_subgraphs->erase(node.subgraph);
      if (!sub_plan.ok()) return sub_plan.status().Prefixed("subgraph '" + node.subgraph + "'");
      compiled.subgraph = sub_plan.value();
      // Ports bind by name: input port P feeds the subgraph's INPUT node named P, output port Q
      // reads its OUTPUT node named Q.
      for (const auto& port : node.inputs) {
        std::int64_t at = compiled.subgraph->FindByName(port.name);
        if (at < 0 || compiled.subgraph->nodes[static_cast<std::size_t>(at)].kind != NodeKind::kInput) {
          return Unprocessable("subgraph '" + node.subgraph + "' has no INPUT node '" + port.name +
                                   "' for the input port of '" + node.name + "'",
                               NodeField(i) + "/inputs");
        }
        compiled.subgraph_inputs.push_back(static_cast<std::size_t>(at));
      }
      for (const auto& port : node.outputs) {
        std::int64_t at = compiled.subgraph->FindByName(port);
        if (at < 0 ||
            compiled.subgraph->nodes[static_cast<std::size_t>(at)].kind != NodeKind::kOutput) {
          return Unprocessable("subgraph '" + node.subgraph + "' has no OUTPUT node '" + port +
                                   "' for the output port of '" + node.name + "'",
                               NodeField(i) + "/outputs");
        }
        compiled.subgraph_outputs.push_back(static_cast<std::size_t>(at));
      }
    }
    if (compiled.kind == NodeKind::kInput) plan->inputs.push_back(i);
    if (compiled.kind == NodeKind::kOutput) plan->outputs.push_back(i);
    plan->nodes.push_back(std::move(compiled));
  }
  // Incoming edges per port, in the canonical (sorted) edge order.
  std::vector<std::set<std::size_t>> successors(plan->nodes.size());
  std::vector<int> indegree(plan->nodes.size(), 0);
  for (const auto& edge : graph.edges) {
    std::size_t from = index_of.at(edge.from_node);
    std::size_t to = index_of.at(edge.to_node);
    plan->nodes[to].ports[static_cast<std::size_t>(edge.to_input)].edges.push_back(
        {from, edge.from_output, edge.weight, edge.ignore_for_sort});
    if (!edge.ignore_for_sort && successors[from].insert(to).second) ++indegree[to];
  }
  // Kahn's topological sort, smallest index (id) first among the ready nodes.
  std::set<std::size_t> ready;
  for (std::size_t i = 0; i < indegree.size(); ++i) {
    if (indegree[i] == 0) ready.insert(i);
  }
  while (!ready.empty()) {
    std::size_t next = *ready.begin();
    ready.erase(ready.begin());
    plan->order.push_back(next);
    for (std::size_t to : successors[next]) {
      if (--indegree[to] == 0) ready.insert(to);
    }
  }
  if (plan->order.size() != plan->nodes.size()) {  // Validate rules this out; kept as a guard
    return Unprocessable("the graph has a cycle without an ignore_for_sort edge", "/edges");
  }
  return std::shared_ptr<const GraphPlan>(std::move(plan));
}

}  // namespace

int NodeArity(NodeKind kind) {
  switch (kind) {
    case NodeKind::kInput: return 0;
    case NodeKind::kSubgraph: return -1;
    case NodeKind::kAtan2:
    case NodeKind::kPow:
    case NodeKind::kMod: return 2;
    case NodeKind::kGreaterThanZero:
    case NodeKind::kEqualToZero: return 3;
    default: return 1;
  }
}

std::int64_t GraphPlan::FindByName(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name == name) return static_cast<std::int64_t>(i);
  }
  return -1;
}

Result<std::shared_ptr<const GraphPlan>> BuildGraphPlan(const Graph& graph,
                                                       const GraphLookup& lookup) {
  std::set<std::string> open_subgraphs;
  return Build(graph, lookup, &open_subgraphs);
}

}  // namespace bblib
