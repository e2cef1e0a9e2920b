// Evaluating a configuration: a topology (a graph behavior) with parameter behaviors bound to
// its INPUT nodes. A parameter's dotted path (`walking_speed.SpeedX`) binds to the INPUT node
// of that name; failing that, to the one INPUT node with a port (input or output) of that name,
// so a file that names ports rather than nodes binds too. Node names win; a port name that
// several INPUT nodes share (such as "out1") binds nothing and is an error when used. Parameters
// that bind to no INPUT node are returned as unused, not an error (a parameter behavior may also
// configure other components). Extra inputs (sensor values) bind the same way, must bind, and
// override a parameter bound to the same node. Pure functions, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/graph.h"
#include "core/status.h"
#include "graph/evaluator.h"

namespace bblib {

struct BoundInputs {
  NamedValues inputs;                   // INPUT node name -> value
  std::vector<std::string> unused;      // parameters that bind to no INPUT node
  std::vector<std::string> unset;       // INPUT nodes left to their defaults
};

// Binds parameters and extra inputs to the evaluator's INPUT nodes (keys of `inputs` are node
// names, ready for GraphEvaluator::Step).
Result<BoundInputs> BindParameters(const GraphEvaluator& evaluator, const ParameterMap& parameters,
                                   const NamedValues& extra_inputs);

struct ConfigurationOutputs {
  NamedValues outputs;              // OUTPUT node name -> value after one step
  std::vector<std::string> unused;  // as BoundInputs::unused
  std::vector<std::string> unset;   // as BoundInputs::unset
};

// One step of `topology` with the bound inputs (a fresh evaluator: recurrent edges carry 0).
// Fails on an invalid graph, an extra input that names no INPUT node, or a non-finite value.
Result<ConfigurationOutputs> EvaluateConfiguration(const Graph& topology,
                                                   const ParameterMap& parameters,
                                                   const NamedValues& extra_inputs,
                                                   const GraphLookup& lookup = nullptr);

}  // namespace bblib
