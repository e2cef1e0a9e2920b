#include "sim_runner/query_weights.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace bblib::sim {

Status QueryWeights::CheckAgainst(const Schema& schema) const {
  for (const auto& [name, w] : state)
    if (schema.FindState(name) < 0)
      return InvalidArgument("weights: the case base has no state feature '" + name + "'",
                             "/state/" + name);
  for (const auto& [name, w] : task)
    if (schema.FindPerformance(name) < 0)
      return InvalidArgument("weights: the case base has no performance feature '" + name + "'",
                             "/task/" + name);
  return Status::Ok();
}

Result<QueryWeights> ParseQueryWeights(const std::string& text, const std::string& file) {
  QueryWeights out;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap())
      return InvalidArgument(file + ": a weights file is a map with 'state' and/or 'task'")
          .With("file", file);
    for (const auto& section : root) {
      const std::string key = section.first.as<std::string>();
      if (key != "state" && key != "task")
        return InvalidArgument(file + ":" + std::to_string(section.first.Mark().line + 1) +
                                   ": unknown section '" + key + "' (state, task)",
                               "/" + key)
            .With("file", file);
      if (!section.second.IsMap())
        return InvalidArgument(file + ": '" + key + "' must map feature names to weights",
                               "/" + key)
            .With("file", file);
      auto& target = key == "state" ? out.state : out.task;
      for (const auto& kv : section.second) {
        const std::string name = kv.first.as<std::string>();
        double w = 0;
        if (!kv.second.IsScalar() || !YAML::convert<double>::decode(kv.second, w) ||
            !std::isfinite(w) || w < 0) {
          const std::string line = std::to_string(kv.second.Mark().line + 1);
          return InvalidArgument(file + ":" + line + ": the weight of " + key + "." + name +
                                     " must be a finite number >= 0",
                                 "/" + key + "/" + name)
              .With("file", file)
              .With("line", line);
        }
        target[name] = w;
      }
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgument(file + ": " + e.what()).With("file", file);
  }
  return out;
}

Result<QueryWeights> LoadQueryWeights(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("weights file " + path + " cannot be read").With("file", path);
  std::stringstream text;
  text << in.rdbuf();
  return ParseQueryWeights(text.str(), path);
}

}  // namespace bblib::sim
