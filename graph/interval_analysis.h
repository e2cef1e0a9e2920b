// Consistency check of a Bagel graph by interval analysis (the idea of c_bagel's interval
// support): given a range for each INPUT node, every node's value range is propagated in
// evaluation order with the enclosures of graph/merge.h and graph/node_functions.h, and every
// place where a value can become singular is reported by node: division by zero, sqrt/asin/
// acos/pow outside their domain, tan at a pole, NaN, overflow to infinity.
//
// Soundness: each node's interval encloses the exact value of that node for every choice of
// inputs in their ranges (bounds rounded outward); repeated edges from one source are grouped,
// other dependencies are not tracked, so ranges can be wider than the truth but never narrower.
// Recurrent (`ignore_for_sort`) edges: the previous step's value starts at 0 and the ranges are
// iterated to a fixed point over all steps (bounds that keep growing are widened to +-inf,
// reported in `widened`). An INPUT without a given range is unbounded (any finite real).
// Pure function, thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/graph.h"
#include "core/status.h"
#include "graph/graph_plan.h"
#include "graph/interval.h"
#include "graph/node_functions.h"

namespace bblib {

struct NodeRange {
  std::string node;  // node name; inside a subgraph "SUBGRAPH node/inner node"
  std::int64_t id = 0;
  std::string type;
  Interval range;    // output port 0, or an OUTPUT node's value
};

struct Singularity {
  std::string node;  // as NodeRange::node
  std::int64_t id = 0;
  std::string type;
  SingularityKind kind = SingularityKind::kNaN;
  std::string message;  // "1/x with x in [-1.5, 0.5] (contains 0)"
};

struct GraphCheckReport {
  std::vector<std::pair<std::string, Interval>> inputs;   // INPUT node -> range used
  std::vector<std::string> unbounded_inputs;              // INPUT nodes given no range
  std::vector<std::pair<std::string, Interval>> outputs;  // OUTPUT node -> range
  std::vector<NodeRange> nodes;                           // every node, in id order
  std::vector<Singularity> singularities;                 // one per node and kind
  std::vector<std::string> widened;  // nodes whose recurrent ranges were widened to +-inf
  int iterations = 1;                // passes until the recurrent ranges were stable

  bool ok() const { return singularities.empty(); }
};

// Checks `graph` with INPUT ranges by node name. Fails (changing nothing) on an invalid graph,
// a range for an unknown INPUT, or a range with lo > hi or a NaN end.
Result<GraphCheckReport> CheckGraph(const Graph& graph,
                                    const std::map<std::string, Interval>& input_ranges,
                                    const GraphLookup& lookup = nullptr);

// The check as a Status, for importing a graph behavior that declares its ranges: ok when no
// singularity is possible and every OUTPUT range lies within its declared range (an OUTPUT
// without a declared range is not constrained); else Unprocessable naming the first singular
// node (details "node", "kind") or the OUTPUT whose range exceeds its declaration ("output").
Status GraphCheckStatus(const GraphCheckReport& report,
                        const std::map<std::string, Interval>& declared_outputs = {});

// The report as text for `bblib check-graph`: inputs, outputs, then each singularity, and a
// last line "ok: no singularities" or "FAILED: N possible singularities".
std::string RenderGraphCheck(const GraphCheckReport& report);

// Parses one `--input NAME=LO:HI` argument (LO and HI are numbers, inf and -inf allowed).
Result<std::pair<std::string, Interval>> ParseInputRange(std::string_view text);

}  // namespace bblib
