// Configuration bodies (POST .../configurations, and inline in experiences) as JSON trees and text.
#include <algorithm>
#include <string>

#include "protocol/codec_tree.h"

namespace bblib {
namespace protocol {
namespace {

constexpr std::size_t kMaxBehaviors = 1000;
constexpr std::size_t kMaxDefinitions = 1000;

}  // namespace

Result<ConfigurationSpec> DecodeConfiguration(const Json& body, const std::string& base,
                                              const ReadOptions& options,
                                              std::vector<Behavior>* definitions) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  if (definitions != nullptr) {
    BBLIB_RETURN_IF_ERROR(CheckKeys(
        body, base, {"name", "topology", "merge_type", "behaviors", "aliases", "definitions"}));
  } else {
    BBLIB_RETURN_IF_ERROR(
        CheckKeys(body, base, {"name", "topology", "merge_type", "behaviors", "aliases"}));
  }
  ConfigurationSpec spec;
  BBLIB_ASSIGN_OR_RETURN(spec.name, GetString(body, "name", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "topology", base, &spec.topology, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "merge_type", base, &spec.merge_type));
  BBLIB_RETURN_IF_ERROR(GetOptionalStrings(body, "aliases", base, &spec.aliases, options));
  BBLIB_ASSIGN_OR_RETURN(const Json* behaviors, Member(body, "behaviors", base));
  std::string field = Pointer(base, "behaviors");
  BBLIB_RETURN_IF_ERROR(ExpectObject(*behaviors, field));
  if (behaviors->size() > kMaxBehaviors) {
    return Status(StatusCode::kTooLarge,
                  "more than " + std::to_string(kMaxBehaviors) + " behaviors", {{"field", field}});
  }
  for (auto it = behaviors->begin(); it != behaviors->end(); ++it) {
    BBLIB_ASSIGN_OR_RETURN(double weight, AsNumber(*it, Pointer(field, it.key())));
    spec.behaviors.emplace_back(it.key(), weight);
  }
  if (definitions != nullptr) {
    definitions->clear();
    if (const Json* list = OptionalMember(body, "definitions")) {
      std::string list_field = Pointer(base, "definitions");
      BBLIB_RETURN_IF_ERROR(ExpectArray(*list, list_field, kMaxDefinitions));
      for (std::size_t i = 0; i < list->size(); ++i) {
        BBLIB_ASSIGN_OR_RETURN(Behavior behavior, DecodeBehavior((*list)[i], Pointer(list_field, i),
                                                                 options, "definitions"));
        definitions->push_back(std::move(behavior));
      }
    }
  }
  Status valid = spec.Validate();
  if (!valid.ok()) {
    auto inner = valid.details().find("field");
    std::string at = inner == valid.details().end() ? "" : inner->second;
    if (at.rfind("/behaviors/", 0) == 0) at = Pointer("/behaviors", at.substr(11));
    return Status(valid.code(), valid.message(), {{"field", base + at}});
  }
  return spec;
}

Json EncodeConfiguration(const ConfigurationSpec& configuration) {
  Json out = Json::object();
  out["name"] = configuration.name;
  if (configuration.topology.empty()) {
    out["topology"] = nullptr;
  } else {
    out["topology"] = configuration.topology;
  }
  out["merge_type"] = configuration.merge_type;
  Json behaviors = Json::object();
  for (const auto& [name, weight] : configuration.behaviors) behaviors[name] = weight;
  out["behaviors"] = std::move(behaviors);
  if (!configuration.aliases.empty()) out["aliases"] = configuration.aliases;
  return out;
}

}  // namespace protocol

Result<ConfigurationSpec> DecodeConfigurationJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(protocol::Json body, protocol::ParseJson(text));
  return protocol::DecodeConfiguration(body, "", {}, nullptr);
}

std::string EncodeConfigurationJson(const ConfigurationSpec& configuration) {
  return protocol::DumpJson(protocol::EncodeConfiguration(configuration));
}

std::string EncodeConfigurationsJson(const std::vector<ConfigurationSpec>& configurations) {
  protocol::Json out = protocol::Json::array();
  for (const auto& c : configurations) out.push_back(protocol::EncodeConfiguration(c));
  return protocol::DumpJson(out);
}

}  // namespace bblib
