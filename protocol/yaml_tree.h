// Internal to protocol/: yaml-cpp loading with errors that name the file and line, conversion
// of YAML nodes into the JSON tree of json_tree.h (so the JSON and YAML forms of a document share
// one decoder) and a deterministic YAML writer for JSON trees. yaml-cpp exceptions are caught
// here and nowhere else. Thread-safe (pure functions).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "protocol/json_tree.h"

namespace bblib::protocol {

// Loads every document of a YAML text. Errors are kInvalidArgument "malformed YAML: ..." with
// details "file" (= label) and "line" (1-based).
Result<std::vector<YAML::Node>> LoadYamlDocuments(std::string_view text, const std::string& label);

// Converts a YAML node into a JSON tree: quoted scalars are strings; plain scalars become null,
// booleans, integers, floats (shortest-form round trip) or strings. Refuses nesting deeper than
// kMaxJsonDepth, more than `max_nodes` nodes (alias expansion), duplicate and non-scalar keys.
// Errors carry "file", "line" and "field".
Result<Json> YamlToJson(const YAML::Node& node, const std::string& label, std::size_t max_nodes);

// The scalar of a plain YAML value as JSON (the rule above); strings when `quoted`.
Json YamlScalarToJson(const std::string& scalar, bool quoted);

// A JSON tree as block YAML: keys in the tree's (sorted) order, strings by YamlString, numbers in
// their shortest round-trip form (-0 as -0.0), so reading it back gives the same tree values.
std::string EmitYaml(const Json& tree);

// A string as a YAML scalar: plain where every YAML reader reads it back as this string,
// double-quoted (JSON escapes) otherwise ("planar pattern", "mm/s", but "\"1\"", "\"true\"").
std::string YamlString(const std::string& text);

// The 1-based line of the node a JSON pointer leads to (the deepest one reached), 0 if unknown.
int YamlLineOf(const YAML::Node& root, const std::string& pointer);

// Adds "file" and, where the status names a field inside `root`, "line" to a status.
Status LocateInYaml(const Status& status, const YAML::Node& root, const std::string& label);

// True when a YAML scalar node was quoted (or tagged !!str) in the text.
bool IsQuoted(const YAML::Node& node);

}  // namespace bblib::protocol
