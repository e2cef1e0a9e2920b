#include "query/parameters.h"

#include <vector>

namespace bblib::query {

Result<ParameterMap> ResolveParameters(const ConfigurationSpec& configuration,
                                       const BehaviorIndex& behaviors) {
  struct Source {
    const Behavior* behavior;
    double weight;
  };
  std::vector<Source> sources;
  for (const auto& [name, weight] : configuration.behaviors) {
    auto it = behaviors.find(name);
    if (it == behaviors.end()) {
      return Unprocessable("configuration '" + configuration.name +
                               "' names unknown behavior '" + name + "'",
                           "/behaviors/" + name);
    }
    if (it->second.kind == BehaviorKind::kParameter) sources.push_back({&it->second, weight});
  }

  ParameterMap out;
  if (configuration.merge_type == "weighted") {
    // Per path: sum_b w_b v_b / sum_b w_b over the behaviors b that have the path.
    std::map<std::string, std::pair<double, double>> sums;  // path -> (sum w v, sum w)
    std::map<std::string, std::pair<double, int>> plain;    // path -> (sum v, count)
    for (const Source& source : sources) {
      for (const auto& [path, value] : source.behavior->parameters) {
        sums[path].first += source.weight * value;
        sums[path].second += source.weight;
        plain[path].first += value;
        plain[path].second += 1;
      }
    }
    for (const auto& [path, sum] : sums) {
      out[path] = sum.second > 0 ? sum.first / sum.second
                                 : plain[path].first / plain[path].second;
    }
    return out;
  }
  // Winner takes all, per path: the largest weight wins, the first listed on ties.
  std::map<std::string, double> best_weight;
  for (const Source& source : sources) {
    for (const auto& [path, value] : source.behavior->parameters) {
      auto it = best_weight.find(path);
      if (it == best_weight.end() || source.weight > it->second) {
        best_weight[path] = source.weight;
        out[path] = value;
      }
    }
  }
  return out;
}

std::string ParameterLayout(const std::string& topology, const ParameterMap& parameters) {
  std::string layout = topology + "\n";
  for (const auto& [path, value] : parameters) layout += path + "\n";
  return layout;
}

}  // namespace bblib::query
