#include "graph/evaluator.h"

#include <cmath>
#include <utility>

#include "graph/merge.h"
#include "graph/node_functions.h"

namespace bblib {

Result<GraphEvaluator> GraphEvaluator::Create(const Graph& graph, const GraphLookup& lookup) {
  auto plan = BuildGraphPlan(graph, lookup);
  if (!plan.ok()) return plan.status();
  return GraphEvaluator(std::move(plan).value());
}

GraphEvaluator::GraphEvaluator(std::shared_ptr<const GraphPlan> plan) : plan_(std::move(plan)) {
  subgraphs_.resize(plan_->nodes.size());
  for (std::size_t i = 0; i < plan_->nodes.size(); ++i) {
    if (plan_->nodes[i].subgraph) {
      subgraphs_[i] = std::make_unique<GraphEvaluator>(plan_->nodes[i].subgraph);
    }
  }
  Reset();
}

GraphEvaluator::GraphEvaluator(GraphEvaluator&&) noexcept = default;
GraphEvaluator& GraphEvaluator::operator=(GraphEvaluator&&) noexcept = default;
GraphEvaluator::~GraphEvaluator() = default;

void GraphEvaluator::Reset() {
  values_.assign(plan_->nodes.size(), {});
  for (std::size_t i = 0; i < plan_->nodes.size(); ++i) {
    values_[i].assign(plan_->nodes[i].output_count, 0.0);
  }
  previous_ = values_;
  for (auto& sub : subgraphs_) {
    if (sub) sub->Reset();
  }
}

std::vector<std::string> GraphEvaluator::InputNames() const {
  std::vector<std::string> names;
  for (std::size_t i : plan_->inputs) names.push_back(plan_->nodes[i].name);
  return names;
}

std::vector<std::string> GraphEvaluator::OutputNames() const {
  std::vector<std::string> names;
  for (std::size_t i : plan_->outputs) names.push_back(plan_->nodes[i].name);
  return names;
}

std::optional<double> GraphEvaluator::NodeValue(std::int64_t id, int output) const {
  for (std::size_t i = 0; i < plan_->nodes.size(); ++i) {
    if (plan_->nodes[i].id != id) continue;
    if (output < 0 || static_cast<std::size_t>(output) >= values_[i].size()) return std::nullopt;
    return values_[i][static_cast<std::size_t>(output)];
  }
  return std::nullopt;
}

Result<NamedValues> GraphEvaluator::Step(const NamedValues& inputs) {
  std::vector<std::optional<double>> external(plan_->nodes.size());
  for (const auto& [name, value] : inputs) {
    std::int64_t at = plan_->FindByName(name);
    if (at < 0 || plan_->nodes[static_cast<std::size_t>(at)].kind != NodeKind::kInput) {
      return Unprocessable("the graph has no INPUT node '" + name + "'", "/inputs/" + name);
    }
    if (!std::isfinite(value)) {
      return InvalidArgument("input '" + name + "' must be a finite number", "/inputs/" + name);
    }
    external[static_cast<std::size_t>(at)] = value;
  }
  Run(external);
  NamedValues outputs;
  for (std::size_t i : plan_->outputs) outputs[plan_->nodes[i].name] = values_[i][0];
  return outputs;
}

void GraphEvaluator::Run(const std::vector<std::optional<double>>& external) {
  previous_ = values_;
  std::vector<WeightedValue> arriving;
  std::vector<double> ports;
  for (std::size_t index : plan_->order) {
    const PlanNode& node = plan_->nodes[index];
    ports.clear();
    for (std::size_t p = 0; p < node.ports.size(); ++p) {
      const PlanPort& port = node.ports[p];
      arriving.clear();
      for (const auto& edge : port.edges) {
        const auto& source = edge.recurrent ? previous_[edge.from] : values_[edge.from];
        arriving.push_back({source[static_cast<std::size_t>(edge.from_output)], edge.weight});
      }
      // An INPUT node's value stands in for its port's default.
      double default_value = port.default_value;
      if (node.kind == NodeKind::kInput && external[index].has_value()) {
        default_value = *external[index];
      }
      ports.push_back(MergeValues(port.merge, port.bias, default_value, arriving));
    }
    std::vector<double>& out = values_[index];
    if (node.kind == NodeKind::kInput && node.ports.empty()) {
      out.assign(out.size(), external[index].value_or(0.0));
    } else if (node.kind == NodeKind::kSubgraph) {
      // The subgraph runs one step of its own: port p feeds its INPUT node subgraph_inputs[p].
      GraphEvaluator& sub = *subgraphs_[index];
      std::vector<std::optional<double>> sub_external(sub.plan_->nodes.size());
      for (std::size_t p = 0; p < ports.size(); ++p) sub_external[node.subgraph_inputs[p]] = ports[p];
      sub.Run(sub_external);
      for (std::size_t k = 0; k < node.subgraph_outputs.size(); ++k) {
        out[k] = sub.values_[node.subgraph_outputs[k]][0];
      }
    } else {
      // Every output port carries the node's one value.
      out.assign(out.size(), ApplyNode(node.kind, ports));
    }
  }
}

}  // namespace bblib
