// Behavior bodies (POST .../behaviors) as JSON trees and text. Graphs go through the Bagel
// reader (protocol/bagel_yaml.h): JSON is YAML, so the graph subtree is dumped and parsed.
#include <string>

#include "protocol/bagel_yaml.h"
#include "protocol/codec_tree.h"
#include "protocol/yaml_tree.h"

namespace bblib {
namespace protocol {
namespace {

constexpr std::size_t kMaxParameters = 10000;

Status DecodeGroup(const Json& group, const std::string& field, const std::string& prefix,
                   ParameterMap* out) {
  if (!group.is_object()) {
    return InvalidArgument(
        std::string("expected a number or an object of parameters, got ") + JsonTypeName(group),
        field);
  }
  if (group.empty()) return Unprocessable("an empty parameter group", field);
  for (auto it = group.begin(); it != group.end(); ++it) {
    const std::string& key = it.key();
    std::string child = Pointer(field, key);
    if (key.empty() || key.find('.') != std::string::npos) {
      return Unprocessable("parameter names are non-empty and have no '.'", child);
    }
    std::string path = prefix.empty() ? key : prefix + "." + key;
    if (it->is_number()) {
      BBLIB_ASSIGN_OR_RETURN(double value, AsNumber(*it, child));
      if (out->size() >= kMaxParameters) {
        return Unprocessable("more than " + std::to_string(kMaxParameters) + " parameters", child);
      }
      (*out)[path] = value;
    } else {
      BBLIB_RETURN_IF_ERROR(DecodeGroup(*it, child, path, out));
    }
  }
  return Status::Ok();
}

// A status from the Bagel reader, re-rooted below `field` (its line is of the dumped text, so
// it is dropped; YAML callers find the line from the field).
Status Reroot(const Status& status, const std::string& field) {
  std::map<std::string, std::string> details;
  auto inner = status.details().find("field");
  details["field"] = field + (inner == status.details().end() ? "" : inner->second);
  return Status(status.code(), status.message(), details);
}

Result<Graph> DecodeGraph(const Json& graph, const std::string& field, const ReadOptions& options,
                          const std::string& label) {
  std::string text;
  if (graph.is_object()) {
    text = DumpJson(graph);
  } else if (graph.is_string()) {
    text = graph.get<std::string>();  // the Bagel YAML text itself
  } else {
    return InvalidArgument(std::string("expected a Bagel graph object, got ") + JsonTypeName(graph),
                           field);
  }
  (void)options;
  Result<Graph> parsed = ParseBagelGraph(text, label);
  if (!parsed.ok()) return Reroot(parsed.status(), field);
  return parsed;
}

Json EncodeGraph(const Graph& graph) {
  std::string yaml = EmitBagelGraph(graph);
  auto documents = LoadYamlDocuments(yaml, "graph");
  if (documents.ok() && documents->size() == 1) {
    auto tree = YamlToJson(documents->front(), "graph", yaml.size() + 1000);
    if (tree.ok()) return std::move(tree).value();
  }
  return yaml;  // DecodeGraph reads the text form as well
}

}  // namespace

Status DecodeParameters(const Json& body, const std::string& base, ParameterMap* out) {
  out->clear();
  return DecodeGroup(body, base, "", out);
}

Json EncodeParameters(const ParameterMap& parameters) {
  Json out = Json::object();
  for (const auto& [path, value] : parameters) {
    Json* node = &out;
    std::size_t start = 0;
    for (std::size_t dot = path.find('.'); dot != std::string::npos && node->is_object();
         dot = path.find('.', start)) {
      Json& child = (*node)[path.substr(start, dot - start)];
      if (child.is_null()) child = Json::object();
      node = &child;
      start = dot + 1;
    }
    // A path that is both a value and a group (refused by Behavior::Validate) keeps the value.
    if (node->is_object()) (*node)[path.substr(start)] = value;
  }
  return out;
}

Result<Behavior> DecodeBehavior(const Json& body, const std::string& base,
                                const ReadOptions& options, const std::string& label) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(
      CheckKeys(body, base, {"name", "type", "parameters", "graph", "aliases", "hash"}));
  Behavior behavior;
  BBLIB_ASSIGN_OR_RETURN(behavior.name, GetString(body, "name", base, options));
  BBLIB_ASSIGN_OR_RETURN(std::string type, GetString(body, "type", base));
  BBLIB_RETURN_IF_ERROR(GetOptionalStrings(body, "aliases", base, &behavior.aliases, options));
  if (type == "parameter" || type == "parameter behavior") {
    behavior.kind = BehaviorKind::kParameter;
    if (body.contains("graph")) {
      return InvalidArgument("a parameter behavior has no graph", Pointer(base, "graph"));
    }
    BBLIB_ASSIGN_OR_RETURN(const Json* parameters, Member(body, "parameters", base));
    BBLIB_RETURN_IF_ERROR(
        DecodeParameters(*parameters, Pointer(base, "parameters"), &behavior.parameters));
  } else if (type == "graph" || type == "graph behavior") {
    behavior.kind = BehaviorKind::kGraph;
    if (body.contains("parameters")) {
      return InvalidArgument("a graph behavior has no parameters", Pointer(base, "parameters"));
    }
    BBLIB_ASSIGN_OR_RETURN(const Json* graph, Member(body, "graph", base));
    BBLIB_ASSIGN_OR_RETURN(behavior.graph,
                           DecodeGraph(*graph, Pointer(base, "graph"), options, label));
  } else {
    return Unprocessable("unknown behavior type '" + type + "' (known: parameter, graph)",
                         Pointer(base, "type"));
  }
  Status valid = behavior.Validate();
  if (!valid.ok()) {
    auto field = valid.details().find("field");
    std::string inner = field == valid.details().end() ? "" : field->second;
    // Behavior::Validate names graph fields relative to the graph.
    if (behavior.kind == BehaviorKind::kGraph && inner != "/name") inner = "/graph" + inner;
    return Status(valid.code(), valid.message(), {{"field", base + inner}});
  }
  return behavior;
}

Json EncodeBehavior(const Behavior& behavior) {
  Json out = Json::object();
  out["name"] = behavior.name;
  out["type"] = BehaviorKindName(behavior.kind);
  if (!behavior.aliases.empty()) out["aliases"] = behavior.aliases;
  if (behavior.kind == BehaviorKind::kParameter) {
    out["parameters"] = EncodeParameters(behavior.parameters);
  } else {
    out["graph"] = EncodeGraph(behavior.graph);
  }
  out["hash"] = behavior.Hash();
  return out;
}

}  // namespace protocol

Result<Behavior> DecodeBehaviorJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(protocol::Json body, protocol::ParseJson(text));
  return protocol::DecodeBehavior(body, "", {}, "graph");
}

std::string EncodeBehaviorJson(const Behavior& behavior) {
  return protocol::DumpJson(protocol::EncodeBehavior(behavior));
}

std::string EncodeBehaviorsJson(const std::vector<Behavior>& behaviors) {
  protocol::Json out = protocol::Json::array();
  for (const auto& behavior : behaviors) out.push_back(protocol::EncodeBehavior(behavior));
  return protocol::DumpJson(out);
}

}  // namespace bblib
