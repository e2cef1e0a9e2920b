// A Bagel behavior graph in bblib's canonical form: nodes with typed input ports (merge type,
// bias, default) and named output ports, and weighted edges between ports. Both YAML dialects
// (index-keyed and name-keyed `model: bagel`) are parsed into this form by protocol/; layout
// (positions, vertices, order) is not kept. Executing graphs is a later component.
// Plain value, thread-compatible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace bblib {

// The merge of the values arriving at an input port (c_bagel's semantics; the evaluator
// documents each formula).
enum class MergeType { kSum, kWeightedSum, kProduct, kMin, kMax, kMedian, kMean, kNorm };

const char* MergeTypeName(MergeType type);  // "SUM", "WEIGHTED_SUM", ...
// Parses a merge type name (upper or lower case); false when unknown.
bool ParseMergeType(const std::string& name, MergeType* out);

// Node types known to the loader: INPUT, OUTPUT, PIPE, SUBGRAPH, DIVIDE, SIN, ASIN, COS, TAN,
// ACOS, TANH, ABS, SQRT, FSIGMOID, ATAN2, POW, MOD, ">0", "==0". Returns the canonical spelling
// (accepting lower case and GREATER_THAN_ZERO / EQUAL_TO_ZERO for the selectors), or "".
std::string CanonicalNodeType(const std::string& type);

struct GraphInput {
  std::string name;  // "in<idx+1>" when the file gives none
  double bias = 0;
  double default_value = 0;
  MergeType merge = MergeType::kSum;
  bool operator==(const GraphInput&) const = default;
};

struct GraphNode {
  std::int64_t id = 0;
  std::string name;  // "<type><id>" when the file gives none
  std::string type;  // canonical node type
  std::vector<GraphInput> inputs;
  std::vector<std::string> outputs;  // output port names, "out<idx+1>" when none given
  std::string subgraph;              // SUBGRAPH nodes: the referenced graph (behavior name)
  bool operator==(const GraphNode&) const = default;
};

struct GraphEdge {
  std::int64_t from_node = 0;
  int from_output = 0;
  std::int64_t to_node = 0;
  int to_input = 0;
  double weight = 1;
  bool ignore_for_sort = false;  // carries the previous step's value (recurrent edge)
  bool operator==(const GraphEdge&) const = default;
  bool operator<(const GraphEdge& o) const;
};

struct Graph {
  std::vector<GraphNode> nodes;  // sorted by id after Canonicalize()
  std::vector<GraphEdge> edges;  // a multiset: repeated edges matter, sorted after Canonicalize()

  // Sorts nodes by id and edges as a multiset, so equal graphs have equal forms.
  void Canonicalize();
  // Strict structure check: unique ids and names, known node types, INPUT nodes without inputs,
  // OUTPUT nodes without outputs, edges between existing nodes and ports, finite numbers, and
  // every cycle broken by an `ignore_for_sort` edge. Fields are JSON pointers into the form.
  Status Validate() const;
  // Canonical JSON form (call Canonicalize() first), used for the content address.
  std::string CanonicalJson() const;

  const GraphNode* FindNode(std::int64_t id) const;
  bool operator==(const Graph&) const = default;
};

}  // namespace bblib
