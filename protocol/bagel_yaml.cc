// Bagel graph YAML: both dialects into core's Graph, and the name-keyed dialect back out.
// Every yaml-cpp exception is caught in this file and becomes a Status naming the file label,
// the line (yaml-cpp's Mark, 1-based) and the field (a JSON pointer into the file's structure).
#include "protocol/bagel_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/canonical.h"

namespace bblib {
namespace {

// Reads one file; `label` and the line of the node at fault go into every error.
class BagelReader {
 public:
  explicit BagelReader(std::string label) : label_(std::move(label)) {}

  Result<Graph> Read(const YAML::Node& root);

 private:
  Status Error(StatusCode code, const std::string& message, const YAML::Node& at,
               const std::string& field) const {
    Status status(code, message);
    status = status.With("file", label_);
    if (!field.empty()) status = status.With("field", field);
    if (at.IsDefined() && at.Mark().line >= 0) {
      status = status.With("line", std::to_string(at.Mark().line + 1));
    }
    return status;
  }
  Status TypeError(const std::string& what, const YAML::Node& at, const std::string& field) const {
    return Error(StatusCode::kInvalidArgument,
                 (field.empty() ? std::string("the document") : field) + " must be " + what, at,
                 field);
  }

  // Scalars. A quoted scalar (tag "!") is a string, never a number or a boolean.
  Status ReadDouble(const YAML::Node& map, const char* key, const std::string& field,
                    double* out) const;
  Status ReadInt(const YAML::Node& map, const char* key, const std::string& field,
                 std::int64_t* out) const;
  Status ReadString(const YAML::Node& map, const char* key, const std::string& field,
                    std::string* out) const;
  Status ReadBool(const YAML::Node& map, const char* key, const std::string& field,
                  bool* out) const;

  Status ReadNode(const YAML::Node& yaml, const std::string& field, GraphNode* node) const;
  Status ReadInputs(const YAML::Node& yaml, const std::string& field, GraphNode* node) const;
  Status ReadOutputs(const YAML::Node& yaml, const std::string& field, GraphNode* node) const;
  Status ReadEdge(const YAML::Node& yaml, const std::string& field, const Graph& graph,
                  GraphEdge* edge) const;
  // Resolves one end of an edge: the node (by id or name) and its port (by index or name).
  Status ReadEnd(const YAML::Node& yaml, const std::string& field, const Graph& graph, bool from,
                 std::int64_t* node_id, int* port) const;

  std::string label_;
};

bool IsQuoted(const YAML::Node& node) { return node.Tag() == "!"; }

Status BagelReader::ReadDouble(const YAML::Node& map, const char* key, const std::string& field,
                               double* out) const {
  YAML::Node value = map[key];
  if (!value.IsDefined() || value.IsNull()) return Status::Ok();
  double parsed = 0;
  if (!value.IsScalar() || IsQuoted(value) || !YAML::convert<double>::decode(value, parsed)) {
    return TypeError("a number", value, field);
  }
  if (!std::isfinite(parsed)) return TypeError("a finite number", value, field);
  *out = parsed;
  return Status::Ok();
}

Status BagelReader::ReadInt(const YAML::Node& map, const char* key, const std::string& field,
                            std::int64_t* out) const {
  YAML::Node value = map[key];
  if (!value.IsDefined() || value.IsNull()) return Status::Ok();
  long long parsed = 0;
  if (!value.IsScalar() || IsQuoted(value) || !YAML::convert<long long>::decode(value, parsed)) {
    return TypeError("an integer", value, field);
  }
  *out = parsed;
  return Status::Ok();
}

Status BagelReader::ReadString(const YAML::Node& map, const char* key, const std::string& field,
                               std::string* out) const {
  YAML::Node value = map[key];
  if (!value.IsDefined() || value.IsNull()) return Status::Ok();
  if (!value.IsScalar()) return TypeError("a string", value, field);
  *out = value.Scalar();
  return Status::Ok();
}

Status BagelReader::ReadBool(const YAML::Node& map, const char* key, const std::string& field,
                             bool* out) const {
  YAML::Node value = map[key];
  if (!value.IsDefined() || value.IsNull()) return Status::Ok();
  bool parsed = false;
  long long number = 0;
  // bagel_gui writes 0/1; YAML booleans are accepted too.
  if (value.IsScalar() && !IsQuoted(value) && YAML::convert<bool>::decode(value, parsed)) {
    *out = parsed;
  } else if (value.IsScalar() && !IsQuoted(value) &&
             YAML::convert<long long>::decode(value, number) && (number == 0 || number == 1)) {
    *out = number == 1;
  } else {
    return TypeError("a boolean (true/false or 0/1)", value, field);
  }
  return Status::Ok();
}

Status BagelReader::ReadInputs(const YAML::Node& yaml, const std::string& field,
                               GraphNode* node) const {
  YAML::Node inputs = yaml["inputs"];
  if (!inputs.IsDefined() || inputs.IsNull()) return Status::Ok();
  if (!inputs.IsSequence()) return TypeError("a list", inputs, field + "/inputs");
  // Ports are placed at their `idx` when every port gives one, else in list order.
  std::vector<std::optional<GraphInput>> ports(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const YAML::Node& port = inputs[i];
    std::string pfield = field + "/inputs/" + std::to_string(i);
    if (!port.IsMap()) return TypeError("a map", port, pfield);
    std::int64_t idx = static_cast<std::int64_t>(i);
    BBLIB_RETURN_IF_ERROR(ReadInt(port, "idx", pfield + "/idx", &idx));
    if (idx < 0 || idx >= static_cast<std::int64_t>(inputs.size())) {
      return Error(StatusCode::kUnprocessable,
                   "input idx " + std::to_string(idx) + " is outside 0.." +
                       std::to_string(inputs.size() - 1),
                   port["idx"], pfield + "/idx");
    }
    auto slot = static_cast<std::size_t>(idx);
    if (ports[slot].has_value()) {
      return Error(StatusCode::kUnprocessable, "input idx " + std::to_string(idx) + " is used twice",
                   port, pfield + "/idx");
    }
    GraphInput input;
    input.name = "in" + std::to_string(idx + 1);
    BBLIB_RETURN_IF_ERROR(ReadString(port, "name", pfield + "/name", &input.name));
    BBLIB_RETURN_IF_ERROR(ReadDouble(port, "bias", pfield + "/bias", &input.bias));
    BBLIB_RETURN_IF_ERROR(ReadDouble(port, "default", pfield + "/default", &input.default_value));
    std::string merge = "SUM";
    BBLIB_RETURN_IF_ERROR(ReadString(port, "type", pfield + "/type", &merge));
    if (!ParseMergeType(merge, &input.merge)) {
      return Error(StatusCode::kUnprocessable, "unknown merge type '" + merge + "'", port["type"],
                   pfield + "/type");
    }
    ports[slot] = input;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < ports.size(); ++i) {
    // Every slot is filled: indices are unique and within 0..size-1.
    if (!names.insert(ports[i]->name).second) {
      return Error(StatusCode::kUnprocessable, "input port '" + ports[i]->name + "' is listed twice",
                   inputs, field + "/inputs");
    }
    node->inputs.push_back(*ports[i]);
  }
  return Status::Ok();
}

Status BagelReader::ReadOutputs(const YAML::Node& yaml, const std::string& field,
                                GraphNode* node) const {
  YAML::Node outputs = yaml["outputs"];
  if (!outputs.IsDefined() || outputs.IsNull()) {
    // Without a list: one output port, none for OUTPUT nodes.
    if (node->type != "OUTPUT") node->outputs.push_back("out1");
    return Status::Ok();
  }
  if (!outputs.IsSequence()) return TypeError("a list", outputs, field + "/outputs");
  std::set<std::string> names;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const YAML::Node& port = outputs[i];
    std::string pfield = field + "/outputs/" + std::to_string(i);
    std::string name = "out" + std::to_string(i + 1);
    if (port.IsScalar()) {
      name = port.Scalar();
    } else if (port.IsMap()) {
      BBLIB_RETURN_IF_ERROR(ReadString(port, "name", pfield + "/name", &name));
    } else {
      return TypeError("a map or a name", port, pfield);
    }
    if (!names.insert(name).second) {
      return Error(StatusCode::kUnprocessable, "output port '" + name + "' is listed twice", port,
                   pfield + "/name");
    }
    node->outputs.push_back(name);
  }
  return Status::Ok();
}

Status BagelReader::ReadNode(const YAML::Node& yaml, const std::string& field,
                             GraphNode* node) const {
  if (!yaml.IsMap()) return TypeError("a map", yaml, field);
  if (!yaml["id"].IsDefined()) {
    return Error(StatusCode::kInvalidArgument, "a node needs an id", yaml, field + "/id");
  }
  BBLIB_RETURN_IF_ERROR(ReadInt(yaml, "id", field + "/id", &node->id));
  if (!yaml["type"].IsDefined()) {
    return Error(StatusCode::kInvalidArgument, "a node needs a type", yaml, field + "/type");
  }
  std::string type;
  BBLIB_RETURN_IF_ERROR(ReadString(yaml, "type", field + "/type", &type));
  node->type = CanonicalNodeType(type);
  if (node->type.empty()) {
    return Error(StatusCode::kUnprocessable, "unknown node type '" + type + "'",
                 yaml["type"].IsDefined() ? yaml["type"] : yaml, field + "/type");
  }
  node->name = node->type + std::to_string(node->id);
  BBLIB_RETURN_IF_ERROR(ReadString(yaml, "name", field + "/name", &node->name));
  if (node->name.empty()) {
    return Error(StatusCode::kInvalidArgument, "a node name is not empty", yaml["name"],
                 field + "/name");
  }
  BBLIB_RETURN_IF_ERROR(ReadString(yaml, "subgraph_name", field + "/subgraph_name",
                                   &node->subgraph));
  BBLIB_RETURN_IF_ERROR(ReadString(yaml, "subgraph", field + "/subgraph", &node->subgraph));
  BBLIB_RETURN_IF_ERROR(ReadInputs(yaml, field, node));
  return ReadOutputs(yaml, field, node);
}

Status BagelReader::ReadEnd(const YAML::Node& yaml, const std::string& field, const Graph& graph,
                            bool from, std::int64_t* node_id, int* port) const {
  const std::string side = from ? "from" : "to";
  const std::string id_key = side + "NodeId";
  const std::string name_key = side + "Node";
  const std::string idx_key = from ? "fromNodeOutputIdx" : "toNodeInputIdx";
  const std::string port_key = from ? "fromNodeOutput" : "toNodeInput";
  // The node: by id (index-keyed dialect) or by name (name-keyed dialect).
  const GraphNode* node = nullptr;
  if (yaml[id_key].IsDefined()) {
    std::int64_t id = 0;
    BBLIB_RETURN_IF_ERROR(ReadInt(yaml, id_key.c_str(), field + "/" + id_key, &id));
    node = graph.FindNode(id);
    if (node == nullptr) {
      return Error(StatusCode::kUnprocessable,
                   "edge " + side + " unknown node id " + std::to_string(id), yaml[id_key],
                   field + "/" + id_key);
    }
  } else if (yaml[name_key].IsDefined()) {
    std::string name;
    BBLIB_RETURN_IF_ERROR(ReadString(yaml, name_key.c_str(), field + "/" + name_key, &name));
    for (const auto& candidate : graph.nodes) {
      if (candidate.name == name) node = &candidate;
    }
    if (node == nullptr) {
      return Error(StatusCode::kUnprocessable, "edge " + side + " unknown node '" + name + "'",
                   yaml[name_key], field + "/" + name_key);
    }
  } else {
    return Error(StatusCode::kInvalidArgument, "an edge needs " + id_key + " or " + name_key, yaml,
                 field + "/" + id_key);
  }
  *node_id = node->id;
  // The port: by index or by name.
  std::size_t count = from ? node->outputs.size() : node->inputs.size();
  std::int64_t index = -1;
  std::string where = field + "/" + idx_key;
  if (yaml[idx_key].IsDefined()) {
    BBLIB_RETURN_IF_ERROR(ReadInt(yaml, idx_key.c_str(), where, &index));
  } else if (yaml[port_key].IsDefined()) {
    where = field + "/" + port_key;
    std::string name;
    BBLIB_RETURN_IF_ERROR(ReadString(yaml, port_key.c_str(), where, &name));
    for (std::size_t p = 0; p < count; ++p) {
      const std::string& port_name = from ? node->outputs[p] : node->inputs[p].name;
      if (port_name == name) index = static_cast<std::int64_t>(p);
    }
    if (index < 0) {
      return Error(StatusCode::kUnprocessable,
                   "node '" + node->name + "' has no " + (from ? "output" : "input") + " port '" +
                       name + "'",
                   yaml[port_key], where);
    }
  } else {
    return Error(StatusCode::kInvalidArgument, "an edge needs " + idx_key + " or " + port_key,
                 yaml, where);
  }
  if (index < 0 || static_cast<std::size_t>(index) >= count) {
    return Error(StatusCode::kUnprocessable,
                 "node '" + node->name + "' has no " + (from ? "output" : "input") + " port " +
                     std::to_string(index) + " (it has " + std::to_string(count) + ")",
                 yaml[idx_key], where);
  }
  *port = static_cast<int>(index);
  return Status::Ok();
}

Status BagelReader::ReadEdge(const YAML::Node& yaml, const std::string& field, const Graph& graph,
                             GraphEdge* edge) const {
  if (!yaml.IsMap()) return TypeError("a map", yaml, field);
  BBLIB_RETURN_IF_ERROR(ReadEnd(yaml, field, graph, true, &edge->from_node, &edge->from_output));
  BBLIB_RETURN_IF_ERROR(ReadEnd(yaml, field, graph, false, &edge->to_node, &edge->to_input));
  BBLIB_RETURN_IF_ERROR(ReadDouble(yaml, "weight", field + "/weight", &edge->weight));
  return ReadBool(yaml, "ignore_for_sort", field + "/ignore_for_sort", &edge->ignore_for_sort);
}

Result<Graph> BagelReader::Read(const YAML::Node& root) {
  if (!root.IsMap()) return TypeError("a map with nodes and edges", root, "");
  YAML::Node model = root["model"];
  if (model.IsDefined() && !(model.IsScalar() && model.Scalar() == "bagel")) {
    return Error(StatusCode::kUnprocessable, "unknown model (expected 'bagel')", model, "/model");
  }
  YAML::Node nodes = root["nodes"];
  if (!nodes.IsDefined() || !nodes.IsSequence()) {
    return TypeError("a list of nodes", nodes.IsDefined() ? nodes : root, "/nodes");
  }
  Graph graph;
  std::set<std::int64_t> ids;
  std::set<std::string> names;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::string field = "/nodes/" + std::to_string(i);
    GraphNode node;
    BBLIB_RETURN_IF_ERROR(ReadNode(nodes[i], field, &node));
    if (!ids.insert(node.id).second) {
      return Error(StatusCode::kUnprocessable, "node id " + std::to_string(node.id) + " is used twice",
                   nodes[i]["id"], field + "/id");
    }
    if (!names.insert(node.name).second) {
      return Error(StatusCode::kUnprocessable, "node name '" + node.name + "' is used twice",
                   nodes[i], field + "/name");
    }
    graph.nodes.push_back(std::move(node));
  }
  YAML::Node edges = root["edges"];
  if (edges.IsDefined() && !edges.IsNull()) {
    if (!edges.IsSequence()) return TypeError("a list of edges", edges, "/edges");
    for (std::size_t i = 0; i < edges.size(); ++i) {
      GraphEdge edge;
      BBLIB_RETURN_IF_ERROR(ReadEdge(edges[i], "/edges/" + std::to_string(i), graph, &edge));
      graph.edges.push_back(edge);
    }
  }
  graph.Canonicalize();
  Status valid = graph.Validate();
  if (!valid.ok()) return valid.With("file", label_);
  return graph;
}

// Emits a string double-quoted, so names such as "true", "~" or ">0" read back as strings.
void EmitString(YAML::Emitter& out, const std::string& text) {
  out << YAML::DoubleQuoted << text;
}

// A number in its shortest round-trip form; a non-finite one (an invalid graph) as YAML's
// .nan/.inf, which ParseBagelGraph refuses.
std::string Number(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  return FormatNumber(value);
}

}  // namespace

Result<Graph> ParseBagelGraph(std::string_view text, const std::string& label) {
  try {
    YAML::Node root = YAML::Load(std::string(text));
    return BagelReader(label).Read(root);
  } catch (const YAML::Exception& e) {
    Status status(StatusCode::kInvalidArgument, "malformed YAML: " + e.msg);
    status = status.With("file", label);
    if (e.mark.line >= 0) status = status.With("line", std::to_string(e.mark.line + 1));
    return status;
  } catch (const std::exception& e) {
    return Status(StatusCode::kInvalidArgument, std::string("cannot read YAML: ") + e.what())
        .With("file", label);
  }
}

bool LooksLikeBagelGraph(std::string_view text) {
  try {
    YAML::Node root = YAML::Load(std::string(text));
    return root.IsMap() && root["nodes"].IsDefined() && root["edges"].IsDefined();
  } catch (const std::exception&) {
    return false;
  }
}

std::string EmitBagelGraph(const Graph& graph) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << "bagel";
  out << YAML::Key << "nodes" << YAML::Value << YAML::BeginSeq;
  for (const auto& node : graph.nodes) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value;
    EmitString(out, node.name);
    out << YAML::Key << "type" << YAML::Value;
    EmitString(out, node.type);
    out << YAML::Key << "id" << YAML::Value << static_cast<long long>(node.id);
    if (!node.subgraph.empty()) {
      out << YAML::Key << "subgraph" << YAML::Value;
      EmitString(out, node.subgraph);
    }
    out << YAML::Key << "inputs" << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < node.inputs.size(); ++i) {
      const auto& port = node.inputs[i];
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "name" << YAML::Value;
      EmitString(out, port.name);
      out << YAML::Key << "idx" << YAML::Value << static_cast<long long>(i);
      out << YAML::Key << "bias" << YAML::Value << Number(port.bias);
      out << YAML::Key << "default" << YAML::Value << Number(port.default_value);
      out << YAML::Key << "type" << YAML::Value << MergeTypeName(port.merge);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "outputs" << YAML::Value << YAML::BeginSeq;
    for (const auto& name : node.outputs) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value;
      EmitString(out, name);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  // Edges by node name and port name, as bagel_gui writes them.
  out << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
  for (const auto& edge : graph.edges) {
    const GraphNode* from = graph.FindNode(edge.from_node);
    const GraphNode* to = graph.FindNode(edge.to_node);
    out << YAML::Flow << YAML::BeginMap;
    if (from != nullptr && static_cast<std::size_t>(edge.from_output) < from->outputs.size()) {
      out << YAML::Key << "fromNode" << YAML::Value;
      EmitString(out, from->name);
      out << YAML::Key << "fromNodeOutput" << YAML::Value;
      EmitString(out, from->outputs[static_cast<std::size_t>(edge.from_output)]);
    } else {  // an invalid graph: keep what it says by index
      out << YAML::Key << "fromNodeId" << YAML::Value << static_cast<long long>(edge.from_node);
      out << YAML::Key << "fromNodeOutputIdx" << YAML::Value << edge.from_output;
    }
    if (to != nullptr && static_cast<std::size_t>(edge.to_input) < to->inputs.size()) {
      out << YAML::Key << "toNode" << YAML::Value;
      EmitString(out, to->name);
      out << YAML::Key << "toNodeInput" << YAML::Value;
      EmitString(out, to->inputs[static_cast<std::size_t>(edge.to_input)].name);
    } else {
      out << YAML::Key << "toNodeId" << YAML::Value << static_cast<long long>(edge.to_node);
      out << YAML::Key << "toNodeInputIdx" << YAML::Value << edge.to_input;
    }
    out << YAML::Key << "weight" << YAML::Value
        << Number(edge.weight);
    out << YAML::Key << "ignore_for_sort" << YAML::Value << (edge.ignore_for_sort ? 1 : 0);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace bblib
