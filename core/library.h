// The content of a library, or of part of it, as plain values: what import reads, export
// writes and merge copies. Names are resolved within the content first (a configuration names
// behaviors of the same content or of the target library). Thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/experience.h"
#include "core/schema.h"

namespace bblib {

struct CaseBaseContent {
  Schema schema;
  std::vector<Behavior> behaviors;
  std::vector<ConfigurationSpec> configurations;
  std::vector<Experience> experiences;
  std::vector<Aggregate> aggregates;
};

struct LibraryContent {
  std::vector<CaseBaseContent> casebases;

  CaseBaseContent* Find(const std::string& casebase);
};

}  // namespace bblib
