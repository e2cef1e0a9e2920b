#include "graph/parameter_binding.h"

#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace bblib {

namespace {

// Binding keys -> INPUT node name: node names first, then port names that one INPUT node has.
class InputBinder {
 public:
  explicit InputBinder(const GraphPlan& plan) {
    for (std::size_t i : plan.inputs) by_node_[plan.nodes[i].name] = plan.nodes[i].name;
    std::map<std::string, std::set<std::string>> owners;
    for (std::size_t i : plan.inputs) {
      const PlanNode& node = plan.nodes[i];
      for (const auto& port : node.ports) owners[port.name].insert(node.name);
      for (const auto& port : node.outputs) owners[port].insert(node.name);
    }
    for (const auto& [port, nodes] : owners) {
      if (nodes.size() == 1) {
        by_port_[port] = *nodes.begin();
      } else {
        ambiguous_.insert(port);
      }
    }
  }

  // The INPUT node a key binds to; "" for none; an error for a port name several nodes share.
  Result<std::string> Find(const std::string& key, const std::string& field) const {
    if (auto it = by_node_.find(key); it != by_node_.end()) return it->second;
    if (auto it = by_port_.find(key); it != by_port_.end()) return it->second;
    if (ambiguous_.count(key) > 0) {
      return Unprocessable("'" + key + "' is a port name of several INPUT nodes; name the node",
                           field);
    }
    return std::string();
  }

 private:
  std::map<std::string, std::string> by_node_;
  std::map<std::string, std::string> by_port_;
  std::set<std::string> ambiguous_;
};

}  // namespace

Result<BoundInputs> BindParameters(const GraphEvaluator& evaluator, const ParameterMap& parameters,
                                   const NamedValues& extra_inputs) {
  InputBinder binder(evaluator.plan());
  BoundInputs bound;
  for (const auto& [path, value] : parameters) {
    auto node = binder.Find(path, "/parameters/" + path);
    if (!node.ok()) return node.status();
    if (node->empty()) {
      bound.unused.push_back(path);
      continue;
    }
    if (!std::isfinite(value)) {
      return InvalidArgument("parameter '" + path + "' must be a finite number",
                             "/parameters/" + path);
    }
    if (bound.inputs.count(*node) > 0) {
      return Unprocessable("parameters bind INPUT node '" + *node + "' twice",
                           "/parameters/" + path);
    }
    bound.inputs[*node] = value;
  }
  for (const auto& [name, value] : extra_inputs) {
    auto node = binder.Find(name, "/inputs/" + name);
    if (!node.ok()) return node.status();
    if (node->empty()) {
      return Unprocessable("the graph has no INPUT node or port '" + name + "'",
                           "/inputs/" + name);
    }
    if (!std::isfinite(value)) {
      return InvalidArgument("input '" + name + "' must be a finite number", "/inputs/" + name);
    }
    bound.inputs[*node] = value;  // a sensor value overrides a parameter of the same node
  }
  for (const auto& name : evaluator.InputNames()) {
    if (bound.inputs.count(name) == 0) bound.unset.push_back(name);
  }
  return bound;
}

Result<ConfigurationOutputs> EvaluateConfiguration(const Graph& topology,
                                                   const ParameterMap& parameters,
                                                   const NamedValues& extra_inputs,
                                                   const GraphLookup& lookup) {
  auto evaluator = GraphEvaluator::Create(topology, lookup);
  if (!evaluator.ok()) return evaluator.status();
  auto bound = BindParameters(evaluator.value(), parameters, extra_inputs);
  if (!bound.ok()) return bound.status();
  auto outputs = evaluator->Step(bound->inputs);
  if (!outputs.ok()) return outputs.status();
  ConfigurationOutputs result;
  result.outputs = std::move(outputs).value();
  result.unused = std::move(bound->unused);
  result.unset = std::move(bound->unset);
  return result;
}

}  // namespace bblib
