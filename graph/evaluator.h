// Executes a Bagel graph one step at a time, with c_bagel's semantics (graph/merge.h,
// graph/node_functions.h, docs/graphs.md). Nodes run in the plan's topological order; a
// non-recurrent edge carries its source's value of this step, an `ignore_for_sort` edge the
// value of the previous step (0 before the first step), which is the evaluator's state. That
// makes recurrent graphs such as a CTRNN possible.
//
// INPUT nodes are set by name: the value becomes the default of the node's input port, which is
// merged as usual (bias + value for SUM); an INPUT node without an input port outputs the value
// itself. An INPUT that is not set uses its port's default (0 without a port). Outputs are the
// OUTPUT nodes' merged port values, by node name. Values are IEEE doubles: 1/0 is inf and
// acos(2) NaN, as in c_bagel (the interval analysis finds where that can happen).
//
// Owns its compiled plan (shared, immutable) and its state; not thread-safe (one evaluator per
// thread, they may share a plan). Errors: Create fails on an invalid graph, Step on an unknown
// input name or a non-finite input; neither changes the state.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/graph.h"
#include "core/status.h"
#include "graph/graph_plan.h"

namespace bblib {

using NamedValues = std::map<std::string, double>;

class GraphEvaluator {
 public:
  static Result<GraphEvaluator> Create(const Graph& graph, const GraphLookup& lookup = nullptr);
  explicit GraphEvaluator(std::shared_ptr<const GraphPlan> plan);
  GraphEvaluator(GraphEvaluator&&) noexcept;
  GraphEvaluator& operator=(GraphEvaluator&&) noexcept;
  ~GraphEvaluator();

  // Runs one step with INPUT values by node name; returns every OUTPUT node's value by name.
  Result<NamedValues> Step(const NamedValues& inputs);
  // Back to the state before the first step (recurrent edges carry 0 again).
  void Reset();

  std::vector<std::string> InputNames() const;   // INPUT node names, in id order
  std::vector<std::string> OutputNames() const;  // OUTPUT node names, in id order
  // A node's value after the last step: output port `output`, or an OUTPUT node's value.
  std::optional<double> NodeValue(std::int64_t id, int output = 0) const;
  const GraphPlan& plan() const { return *plan_; }

 private:
  // One step; `external` holds a value per node index (set for INPUT nodes only).
  void Run(const std::vector<std::optional<double>>& external);

  std::shared_ptr<const GraphPlan> plan_;
  std::vector<std::vector<double>> values_;    // per node, per output port (OUTPUT: slot 0)
  std::vector<std::vector<double>> previous_;  // the values of the step before
  std::vector<std::unique_ptr<GraphEvaluator>> subgraphs_;  // per node, SUBGRAPH nodes only
};

}  // namespace bblib
