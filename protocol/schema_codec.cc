// Schema bodies (POST /v1/casebases) as JSON trees and text.
#include <string>

#include "protocol/codec_tree.h"

namespace bblib {
namespace protocol {
namespace {

constexpr std::size_t kMaxFeatures = 1000;

}  // namespace

Status DecodeStateFeature(const Json& body, const std::string& base, const ReadOptions& options,
                          StateFeature* out) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(
      CheckKeys(body, base, {"name", "unit", "min", "max", "step", "weight", "aliases"}));
  BBLIB_ASSIGN_OR_RETURN(out->name, GetString(body, "name", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "unit", base, &out->unit, options));
  BBLIB_ASSIGN_OR_RETURN(out->min, GetNumber(body, "min", base));
  BBLIB_ASSIGN_OR_RETURN(out->max, GetNumber(body, "max", base));
  BBLIB_ASSIGN_OR_RETURN(out->step, GetNumber(body, "step", base));
  BBLIB_RETURN_IF_ERROR(GetOptionalNumber(body, "weight", base, &out->weight));
  return GetOptionalStrings(body, "aliases", base, &out->aliases, options);
}

Status DecodePerformanceFeature(const Json& body, const std::string& base,
                                const ReadOptions& options, PerformanceFeature* out) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(
      CheckKeys(body, base, {"name", "unit", "min", "max", "kind", "optimum", "aliases"}));
  BBLIB_ASSIGN_OR_RETURN(out->name, GetString(body, "name", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "unit", base, &out->unit, options));
  BBLIB_ASSIGN_OR_RETURN(out->min, GetNumber(body, "min", base));
  BBLIB_ASSIGN_OR_RETURN(out->max, GetNumber(body, "max", base));
  BBLIB_ASSIGN_OR_RETURN(std::string kind, GetString(body, "kind", base));
  if (kind == "action") {
    out->kind = PerformanceKind::kAction;
  } else if (kind == "meta") {
    out->kind = PerformanceKind::kMeta;
  } else {
    return Unprocessable("unknown kind '" + kind + "' (known: action, meta)",
                         Pointer(base, "kind"));
  }
  std::string optimum;
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "optimum", base, &optimum));
  if (optimum.empty()) {
    out->optimum = Optimum::kNone;
  } else if (optimum == "min") {
    out->optimum = Optimum::kMin;
  } else if (optimum == "max") {
    out->optimum = Optimum::kMax;
  } else {
    return Unprocessable("unknown optimum '" + optimum + "' (known: min, max)",
                         Pointer(base, "optimum"));
  }
  return GetOptionalStrings(body, "aliases", base, &out->aliases, options);
}

namespace {

Status DecodeParameterRange(const Json& body, const std::string& base, const ReadOptions& options,
                            ParameterRange* out) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(CheckKeys(body, base, {"name", "unit", "min", "max"}));
  BBLIB_ASSIGN_OR_RETURN(out->name, GetString(body, "name", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "unit", base, &out->unit, options));
  BBLIB_ASSIGN_OR_RETURN(out->min, GetNumber(body, "min", base));
  BBLIB_ASSIGN_OR_RETURN(out->max, GetNumber(body, "max", base));
  return Status::Ok();
}

// Reads the array member `key` element by element with `decode`.
template <typename T, typename Decode>
Status DecodeList(const Json& body, std::string_view key, const std::string& base, bool required,
                  Decode decode, std::vector<T>* out) {
  const Json* list = OptionalMember(body, key);
  if (list == nullptr) {
    if (!required) return Status::Ok();
    BBLIB_ASSIGN_OR_RETURN(list, Member(body, key, base));
  }
  std::string field = Pointer(base, key);
  BBLIB_RETURN_IF_ERROR(ExpectArray(*list, field, kMaxFeatures));
  out->resize(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    BBLIB_RETURN_IF_ERROR(decode((*list)[i], Pointer(field, i), &(*out)[i]));
  }
  return Status::Ok();
}

Json Aliases(const std::vector<std::string>& aliases) {
  Json out = Json::array();
  for (const auto& alias : aliases) out.push_back(alias);
  return out;
}

}  // namespace

Result<Schema> DecodeSchema(const Json& body, const std::string& base, const ReadOptions& options) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(
      CheckKeys(body, base, {"name", "state_features", "performance_features", "parameters"}));
  Schema schema;
  BBLIB_ASSIGN_OR_RETURN(schema.name, GetString(body, "name", base, options));
  auto state = [&](const Json& j, const std::string& f, StateFeature* o) {
    return DecodeStateFeature(j, f, options, o);
  };
  auto performance = [&](const Json& j, const std::string& f, PerformanceFeature* o) {
    return DecodePerformanceFeature(j, f, options, o);
  };
  auto parameter = [&](const Json& j, const std::string& f, ParameterRange* o) {
    return DecodeParameterRange(j, f, options, o);
  };
  BBLIB_RETURN_IF_ERROR(DecodeList(body, "state_features", base, true, state, &schema.state));
  BBLIB_RETURN_IF_ERROR(
      DecodeList(body, "performance_features", base, true, performance, &schema.performance));
  BBLIB_RETURN_IF_ERROR(DecodeList(body, "parameters", base, false, parameter, &schema.parameters));
  Status valid = schema.Validate();
  if (!valid.ok()) {
    auto field = valid.details().find("field");
    if (field != valid.details().end() && !base.empty()) {
      return Status(valid.code(), valid.message(), {{"field", base + field->second}});
    }
    return valid;
  }
  return schema;
}

Json EncodeSchema(const Schema& schema) {
  Json out = Json::object();
  out["name"] = schema.name;
  Json state = Json::array();
  for (const auto& f : schema.state) {
    Json j = {{"name", f.name}, {"unit", f.unit}, {"min", f.min},
              {"max", f.max},   {"step", f.step}, {"weight", f.weight}};
    if (!f.aliases.empty()) j["aliases"] = Aliases(f.aliases);
    state.push_back(std::move(j));
  }
  Json performance = Json::array();
  for (const auto& f : schema.performance) {
    Json j = {{"name", f.name},
              {"unit", f.unit},
              {"min", f.min},
              {"max", f.max},
              {"kind", PerformanceKindName(f.kind)}};
    if (f.optimum != Optimum::kNone) j["optimum"] = OptimumName(f.optimum);
    if (!f.aliases.empty()) j["aliases"] = Aliases(f.aliases);
    performance.push_back(std::move(j));
  }
  Json parameters = Json::array();
  for (const auto& p : schema.parameters) {
    parameters.push_back({{"name", p.name}, {"unit", p.unit}, {"min", p.min}, {"max", p.max}});
  }
  out["state_features"] = std::move(state);
  out["performance_features"] = std::move(performance);
  out["parameters"] = std::move(parameters);
  return out;
}

}  // namespace protocol

Result<Schema> DecodeSchemaJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(protocol::Json body, protocol::ParseJson(text));
  return protocol::DecodeSchema(body, "", {});
}

std::string EncodeSchemaJson(const Schema& schema) {
  return protocol::DumpJson(protocol::EncodeSchema(schema));
}

}  // namespace bblib
