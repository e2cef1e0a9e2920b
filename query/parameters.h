// Resolution of a configuration's parameters from its parameter behaviors (the `parameters` of
// a query's choice), and the parameter layout that the `average` ballpark compares.
//
// Rule (docs/query.md): `wta` takes each dotted path from the behavior with the largest weight
// that has it (ties: the behavior listed first); `weighted` takes, per path, the weighted mean
// over the behaviors that have it (the plain mean when their weights sum to 0). Graph behaviors
// contribute no parameters. Pure functions, thread-safe.
#pragma once

#include <map>
#include <string>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/status.h"

namespace bblib::query {

// Behaviors by name and by alias.
using BehaviorIndex = std::map<std::string, Behavior>;

// Fails with kUnprocessable naming a behavior the index does not have.
Result<ParameterMap> ResolveParameters(const ConfigurationSpec& configuration,
                                       const BehaviorIndex& behaviors);

// "topology\n" followed by the sorted parameter paths, one per line.
std::string ParameterLayout(const std::string& topology, const ParameterMap& parameters);

}  // namespace bblib::query
