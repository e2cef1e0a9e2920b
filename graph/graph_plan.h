// A Bagel graph compiled for execution: node kinds with their arity checked, the incoming
// edges of every input port, the evaluation order (a topological sort over the edges that are
// not `ignore_for_sort`, ties broken by node id) and the compiled subgraphs of SUBGRAPH nodes.
// Shared by the evaluator and the interval analysis. Immutable once built, so one plan may be
// shared between threads; BuildGraphPlan fails with a Status naming the node at fault.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/graph.h"
#include "core/status.h"

namespace bblib {

// Resolves a SUBGRAPH node's graph by name (a graph behavior in the library). May be empty when
// the graph has no SUBGRAPH nodes.
using GraphLookup = std::function<Result<Graph>(const std::string& name)>;

enum class NodeKind {
  kInput, kOutput, kPipe, kSubgraph, kDivide, kSin, kAsin, kCos, kTan, kAcos, kTanh, kAbs,
  kSqrt, kFsigmoid, kAtan2, kPow, kMod, kGreaterThanZero, kEqualToZero,
};

// The number of input ports a node kind takes (-1: any, as SUBGRAPH).
int NodeArity(NodeKind kind);

struct PlanEdge {
  std::size_t from = 0;  // node index in GraphPlan::nodes
  int from_output = 0;
  double weight = 1;
  bool recurrent = false;  // ignore_for_sort: carries the previous step's value
};

struct PlanPort {
  std::string name;
  MergeType merge = MergeType::kSum;
  double bias = 0;
  double default_value = 0;
  std::vector<PlanEdge> edges;
};

struct GraphPlan;

struct PlanNode {
  std::int64_t id = 0;
  std::string name;
  std::string type;
  NodeKind kind = NodeKind::kPipe;
  std::vector<PlanPort> ports;
  std::vector<std::string> outputs;  // output port names
  std::size_t output_count = 0;      // values kept per node: max(1, output ports)
  // SUBGRAPH: the compiled graph, the INPUT node fed by each input port (by the port's name) and
  // the OUTPUT node read by each output port (by the port's name), as indices into its nodes.
  std::shared_ptr<const GraphPlan> subgraph;
  std::vector<std::size_t> subgraph_inputs;
  std::vector<std::size_t> subgraph_outputs;
};

struct GraphPlan {
  std::vector<PlanNode> nodes;     // in id order
  std::vector<std::size_t> order;  // evaluation order
  std::vector<std::size_t> inputs;   // INPUT nodes, in id order
  std::vector<std::size_t> outputs;  // OUTPUT nodes, in id order

  // Index of the node with this name, or -1.
  std::int64_t FindByName(const std::string& name) const;
};

// Validates the graph (Graph::Validate plus arity and subgraph ports) and compiles it.
// Subgraphs are resolved through `lookup`; a graph that contains itself is an error.
Result<std::shared_ptr<const GraphPlan>> BuildGraphPlan(const Graph& graph,
                                                       const GraphLookup& lookup = nullptr);

}  // namespace bblib
