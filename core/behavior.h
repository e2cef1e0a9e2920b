// Behaviors (SPEC section 2): a parameter behavior (a nested map of numeric parameters, held
// flat by dotted path) or a graph behavior (a Bagel graph). Content-addressed: the identity is
// the SHA-256 of the canonical JSON form without the name. Plain value, thread-compatible.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/graph.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib {

enum class BehaviorKind { kParameter, kGraph };
const char* BehaviorKindName(BehaviorKind kind);  // "parameter", "graph"

// Dotted path -> value, such as {"walking_speed.SpeedX": 50}. Keys never start or end with a
// dot and have no empty segment; a path is never both a value and a prefix of another path.
using ParameterMap = std::map<std::string, double>;

struct Behavior {
  std::string name;
  std::vector<std::string> aliases;  // further names of the same content (not hashed)
  BehaviorKind kind = BehaviorKind::kParameter;
  ParameterMap parameters;  // kParameter
  Graph graph;              // kGraph (canonicalized)

  // Checks the name (non-empty, printable, no '~' but as the merge's rename suffix), finite
  // parameters and well-formed paths, or the graph's structure.
  Status Validate() const;
  // Checks that every parameter lies within the schema's ranges where the schema has one.
  Status CheckRanges(const Schema& schema) const;

  // {"graph":{...},"type":"graph"} or {"parameters":{nested, sorted},"type":"parameter"}.
  std::string CanonicalJson() const;
  // Lower-case hex SHA-256 of CanonicalJson().
  std::string Hash() const;
};

// Nested canonical JSON for a parameter map: {"posture":{"BodyHeight":0.26},...}.
std::string ParametersCanonicalJson(const ParameterMap& parameters);

// A name that is free for `hash`: `name~<first 8 hex digits of hash>` (the merge rename rule).
std::string RenamedName(const std::string& name, const std::string& hash);

// Checks a behavior or configuration name: 1..200 bytes, no control characters, no '/'.
Status ValidateName(const std::string& name, const std::string& field);

}  // namespace bblib
