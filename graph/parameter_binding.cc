#include "graph/parameter_binding.h"

#include <cmath>
#include <set>
#include <utility>

namespace bblib {

Result<BoundInputs> BindParameters(const GraphEvaluator& evaluator, const ParameterMap& parameters,
                                   const NamedValues& extra_inputs) {
  std::vector<std::string> names = evaluator.InputNames();
  std::set<std::string> inputs(names.begin(), names.end());
  BoundInputs bound;
  for (const auto& [path, value] : parameters) {
    if (inputs.count(path) == 0) {
      bound.unused.push_back(path);
      continue;
    }
    if (!std::isfinite(value)) {
      return InvalidArgument("parameter '" + path + "' must be a finite number",
                             "/parameters/" + path);
    }
    bound.inputs[path] = value;
  }
  for (const auto& [name, value] : extra_inputs) {
    if (inputs.count(name) == 0) {
      return Unprocessable("the graph has no INPUT node '" + name + "'", "/inputs/" + name);
    }
    if (!std::isfinite(value)) {
      return InvalidArgument("input '" + name + "' must be a finite number", "/inputs/" + name);
    }
    bound.inputs[name] = value;  // a sensor value overrides a parameter of the same name
  }
  for (const auto& name : names) {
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
