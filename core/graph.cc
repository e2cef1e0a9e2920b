#include "core/graph.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "core/canonical.h"

namespace bblib {
namespace {

constexpr std::array<const char*, 8> kMergeNames = {
    "SUM", "WEIGHTED_SUM", "PRODUCT", "MIN", "MAX", "MEDIAN", "MEAN", "NORM"};

constexpr std::array<const char*, 19> kNodeTypes = {
    "INPUT", "OUTPUT", "PIPE", "SUBGRAPH", "DIVIDE", "SIN",   "ASIN", "COS",  "TAN", "ACOS",
    "TANH",  "ABS",    "SQRT", "FSIGMOID", "ATAN2",  "POW",   "MOD",  ">0",   "==0"};

std::string Upper(const std::string& text) {
  std::string out = text;
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

const char* MergeTypeName(MergeType type) { return kMergeNames[static_cast<std::size_t>(type)]; }

bool ParseMergeType(const std::string& name, MergeType* out) {
  std::string upper = Upper(name);
  for (std::size_t i = 0; i < kMergeNames.size(); ++i) {
    if (upper == kMergeNames[i]) {
      *out = static_cast<MergeType>(i);
      return true;
    }
  }
  return false;
}

std::string CanonicalNodeType(const std::string& type) {
  std::string upper = Upper(type);
  if (upper == "GREATER_THAN_ZERO" || upper == "GREATER_THAN_0") return ">0";
  if (upper == "EQUAL_TO_ZERO" || upper == "EQUAL_TO_0") return "==0";
  for (const char* known : kNodeTypes) {
    if (upper == known) return known;
  }
  return "";
}

bool GraphEdge::operator<(const GraphEdge& o) const {
  return std::tie(from_node, from_output, to_node, to_input, weight, ignore_for_sort) <
         std::tie(o.from_node, o.from_output, o.to_node, o.to_input, o.weight, o.ignore_for_sort);
}

void Graph::Canonicalize() {
  std::sort(nodes.begin(), nodes.end(),
            [](const GraphNode& a, const GraphNode& b) { return a.id < b.id; });
  std::sort(edges.begin(), edges.end());
}

const GraphNode* Graph::FindNode(std::int64_t id) const {
  for (const auto& node : nodes) {
    if (node.id == id) return &node;
  }
  return nullptr;
}

Status Graph::Validate() const {
  if (nodes.empty()) return Unprocessable("a graph needs nodes", "/nodes");
  std::set<std::int64_t> ids;
  std::set<std::string> names;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& node = nodes[i];
    std::string field = "/nodes/" + std::to_string(i);
    if (!ids.insert(node.id).second) {
      return Unprocessable("node id " + std::to_string(node.id) + " is used twice", field + "/id");
    }
    if (node.name.empty()) return Unprocessable("a node needs a name", field + "/name");
    if (!IsValidUtf8(node.name)) return InvalidArgument("names must be valid UTF-8", field + "/name");
    if (!names.insert(node.name).second) {
      return Unprocessable("node name '" + node.name + "' is used twice", field + "/name");
    }
    if (CanonicalNodeType(node.type) != node.type || node.type.empty()) {
      return Unprocessable("unknown node type '" + node.type + "'", field + "/type");
    }
    if (node.type == "INPUT" && node.outputs.empty()) {
      return Unprocessable("an INPUT node needs an output port", field + "/outputs");
    }
    if (node.type == "OUTPUT" && !node.outputs.empty()) {
      return Unprocessable("an OUTPUT node has no output ports", field + "/outputs");
    }
    if (node.type == "SUBGRAPH" && node.subgraph.empty()) {
      return Unprocessable("a SUBGRAPH node names its graph", field + "/subgraph");
    }
    if (!IsValidUtf8(node.subgraph)) {
      return InvalidArgument("names must be valid UTF-8", field + "/subgraph");
    }
    if (node.type != "INPUT" && node.type != "SUBGRAPH" && node.inputs.empty()) {
      return Unprocessable("a " + node.type + " node needs an input port", field + "/inputs");
    }
    std::set<std::string> ports;
    for (std::size_t p = 0; p < node.inputs.size(); ++p) {
      const auto& port = node.inputs[p];
      std::string pfield = field + "/inputs/" + std::to_string(p);
      if (!std::isfinite(port.bias) || !std::isfinite(port.default_value)) {
        return InvalidArgument("bias and default must be finite numbers", pfield);
      }
      if (!IsValidUtf8(port.name)) {
        return InvalidArgument("port names must be valid UTF-8", pfield + "/name");
      }
      if (!ports.insert(port.name).second) {
        return Unprocessable("input port '" + port.name + "' is listed twice", pfield + "/name");
      }
    }
    std::set<std::string> outs;
    for (std::size_t p = 0; p < node.outputs.size(); ++p) {
      if (!IsValidUtf8(node.outputs[p])) {
        return InvalidArgument("port names must be valid UTF-8",
                               field + "/outputs/" + std::to_string(p));
      }
      if (!outs.insert(node.outputs[p]).second) {
        return Unprocessable("output port '" + node.outputs[p] + "' is listed twice",
                             field + "/outputs/" + std::to_string(p));
      }
    }
  }
  // Edges: existing nodes and ports, finite weights.
  std::map<std::int64_t, std::vector<std::int64_t>> sorted_successors;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& edge = edges[i];
    std::string field = "/edges/" + std::to_string(i);
    const GraphNode* from = FindNode(edge.from_node);
    const GraphNode* to = FindNode(edge.to_node);
    if (from == nullptr) {
      return Unprocessable("edge from unknown node " + std::to_string(edge.from_node),
                           field + "/from");
    }
    if (to == nullptr) {
      return Unprocessable("edge to unknown node " + std::to_string(edge.to_node), field + "/to");
    }
    if (edge.from_output < 0 || static_cast<std::size_t>(edge.from_output) >= from->outputs.size()) {
      return Unprocessable("edge from output " + std::to_string(edge.from_output) + " of node '" +
                               from->name + "', which has " +
                               std::to_string(from->outputs.size()) + " outputs",
                           field + "/from_output");
    }
    if (edge.to_input < 0 || static_cast<std::size_t>(edge.to_input) >= to->inputs.size()) {
      return Unprocessable("edge to input " + std::to_string(edge.to_input) + " of node '" +
                               to->name + "', which has " + std::to_string(to->inputs.size()) +
                               " inputs",
                           field + "/to_input");
    }
    if (!std::isfinite(edge.weight)) {
      return InvalidArgument("edge weight must be a finite number", field + "/weight");
    }
    if (!edge.ignore_for_sort) sorted_successors[edge.from_node].push_back(edge.to_node);
  }
  // Every cycle must contain an ignore_for_sort edge: the sorted edges form a DAG (Kahn).
  std::map<std::int64_t, int> indegree;
  for (const auto& node : nodes) indegree[node.id] = 0;
  for (const auto& [from, tos] : sorted_successors) {
    for (auto to : tos) ++indegree[to];
  }
  std::vector<std::int64_t> ready;
  for (const auto& [id, degree] : indegree) {
    if (degree == 0) ready.push_back(id);
  }
  std::size_t visited = 0;
  while (!ready.empty()) {
    std::int64_t id = ready.back();
    ready.pop_back();
    ++visited;
    for (auto to : sorted_successors[id]) {
      if (--indegree[to] == 0) ready.push_back(to);
    }
  }
  if (visited != nodes.size()) {
    return Unprocessable("the graph has a cycle without an ignore_for_sort edge", "/edges");
  }
  return Status::Ok();
}

std::string Graph::CanonicalJson() const {
  std::string out = "{\"edges\":[";
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& e = edges[i];
    if (i > 0) out += ",";
    out += "{\"from\":" + std::to_string(e.from_node) +
           ",\"from_output\":" + std::to_string(e.from_output) +
           ",\"ignore_for_sort\":" + (e.ignore_for_sort ? "true" : "false") +
           ",\"to\":" + std::to_string(e.to_node) + ",\"to_input\":" + std::to_string(e.to_input) +
           ",\"weight\":" + FormatNumber(e.weight) + "}";
  }
  out += "],\"nodes\":[";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& n = nodes[i];
    if (i > 0) out += ",";
    out += "{\"id\":" + std::to_string(n.id) + ",\"inputs\":[";
    for (std::size_t p = 0; p < n.inputs.size(); ++p) {
      const auto& in = n.inputs[p];
      if (p > 0) out += ",";
      out += "{\"bias\":" + FormatNumber(in.bias) +
             ",\"default\":" + FormatNumber(in.default_value) +
             ",\"merge\":" + JsonQuote(MergeTypeName(in.merge)) + ",\"name\":" + JsonQuote(in.name) +
             "}";
    }
    out += "],\"name\":" + JsonQuote(n.name) + ",\"outputs\":[";
    for (std::size_t p = 0; p < n.outputs.size(); ++p) {
      if (p > 0) out += ",";
      out += JsonQuote(n.outputs[p]);
    }
    out += "]";
    if (!n.subgraph.empty()) out += ",\"subgraph\":" + JsonQuote(n.subgraph);
    out += ",\"type\":" + JsonQuote(n.type) + "}";
  }
  out += "]}";
  return out;
}

}  // namespace bblib
