// Declared input and output ranges of graph behaviors, and the interval check that runs on
// import (docs/graphs.md, "Declared ranges"). A graph behavior NAME declares its ranges in a
// companion parameter behavior named `NAME#ranges` whose parameters are
// `inputs.<INPUT node>.lo|hi` and `outputs.<OUTPUT node>.lo|hi` (an end left out is unbounded).
// The companion is an ordinary content-addressed parameter behavior, so every store keeps it
// without a schema change. In a Bagel YAML file the ranges are a top-level `ranges:` key:
//   ranges: {inputs: {x: [0, 1]}, outputs: {OUTPUT4: [-10, 10]}}
// Pure functions, thread-safe. Errors name the file label and the field (a JSON pointer).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "core/behavior.h"
#include "core/library.h"
#include "core/status.h"
#include "graph/interval.h"

namespace bblib {

struct DeclaredRanges {
  std::map<std::string, Interval> inputs;   // INPUT node name -> declared range
  std::map<std::string, Interval> outputs;  // OUTPUT node name -> declared range
  bool empty() const { return inputs.empty() && outputs.empty(); }
  bool operator==(const DeclaredRanges&) const = default;
};

// "NAME#ranges".
std::string RangesBehaviorName(const std::string& graph_name);

// The `ranges:` key of a Bagel YAML/JSON file (empty ranges when the key is absent). Refuses a
// range that is not a list of two numbers with lo <= hi (".inf", "-.inf" allowed), by field.
Result<DeclaredRanges> ParseDeclaredRanges(std::string_view bagel_text, const std::string& label);

// The companion parameter behavior of `graph_name` holding `ranges` (finite ends only).
Result<Behavior> RangesBehavior(const std::string& graph_name, const DeclaredRanges& ranges);
// The ranges a companion behavior holds; refuses paths outside the scheme above.
Result<DeclaredRanges> RangesFromBehavior(const Behavior& companion);

// The import rule: for every graph behavior of `content` whose companion is in `content` too,
// runs CheckGraph with the declared input ranges (SUBGRAPHs resolved among the content's graph
// behaviors; an INPUT without a declaration is unbounded) and refuses (Unprocessable, details
// "behavior", "node", "kind" or "output") when a singularity is possible or an OUTPUT range is
// not within its declaration. A declaration naming no INPUT/OUTPUT node is refused too.
Status CheckDeclaredRanges(const CaseBaseContent& content, const std::string& label);

}  // namespace bblib
