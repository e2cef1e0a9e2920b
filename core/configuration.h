// Configurations (SPEC section 2), the solution of a case: an optional topology (a graph
// behavior), one or more weighted parameter behaviors and a merge type. A ConfigurationSpec
// names its behaviors as a client does; a Configuration refers to them by content hash and is
// itself content-addressed. Plain values, thread-compatible.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace bblib {

// Merge types of a configuration's behaviors: "wta" (winner takes all) and "weighted".
bool IsKnownConfigurationMerge(const std::string& merge_type);

struct ConfigurationSpec {
  std::string name;
  std::vector<std::string> aliases;  // further names of the same content
  std::string topology;  // graph behavior name, empty for none
  std::vector<std::pair<std::string, double>> behaviors;  // behavior name -> weight
  std::string merge_type = "wta";

  // Name, at least one behavior, each once, weights finite and >= 0, known merge type.
  Status Validate() const;
};

struct Configuration {
  std::string name;
  std::string topology_hash;                 // empty for none
  std::map<std::string, double> behaviors;   // behavior hash -> weight
  std::string merge_type = "wta";

  // {"behaviors":[[hash,weight],...],"merge_type":"wta","topology":hash|null}.
  std::string CanonicalJson() const;
  std::string Hash() const;
};

}  // namespace bblib
