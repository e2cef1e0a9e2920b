// Bagel behavior graphs in YAML (both dialects: the index-keyed one of
// tests/data/bagel/simpleTest.yml and the name-keyed `model: bagel` one of gui_test_graph.yml),
// parsed into core's canonical Graph and written back in the name-keyed dialect.
// Thread-safe (pure functions). Errors name the file label, the line and the field.
#pragma once

#include <string>
#include <string_view>

#include "core/graph.h"
#include "core/status.h"

namespace bblib {

// Parses a graph from YAML text (JSON text is accepted too: it is YAML). The result is
// canonicalized and validated (Graph::Validate). `label` names the source in errors (a path).
Result<Graph> ParseBagelGraph(std::string_view text, const std::string& label);

// True when the text looks like a Bagel graph (top-level `nodes` and `edges`).
bool LooksLikeBagelGraph(std::string_view text);

// The graph in the name-keyed dialect (`model: bagel`), which ParseBagelGraph reads back to an
// equal Graph.
std::string EmitBagelGraph(const Graph& graph);

}  // namespace bblib
