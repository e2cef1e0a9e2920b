// Experience bodies (POST .../experiences, one or a batch) and the experience log entries of the
// library document, as JSON trees and text.
#include <cmath>
#include <string>
#include <vector>

#include "protocol/codec_tree.h"

namespace bblib {
namespace protocol {
namespace {

// The feature named exactly `key` (its canonical name), else Schema's lookup by normalized name
// and alias. Normalized names and aliases are unique within a schema (Schema::Validate), so an
// exact canonical match is the feature the full lookup would find; it skips normalizing every
// feature name per key, which dominated decoding a complete experience.
template <typename Feature, typename Find>
int FindFeature(const std::vector<Feature>& features, const std::string& key, Find find) {
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (features[i].name == key) return static_cast<int>(i);
  }
  return find(key);
}

Status DecodeState(const Json& body, const std::string& field, const Schema& schema,
                   ExperienceForm form, std::vector<double>* out) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, field));
  out->assign(schema.state.size(), kAbsent);
  for (auto it = body.begin(); it != body.end(); ++it) {
    std::string at = Pointer(field, it.key());
    int index = FindFeature(schema.state, it.key(),
                            [&](const std::string& k) { return schema.FindState(k); });
    if (index < 0) return Unprocessable("unknown state feature '" + it.key() + "'", at);
    auto i = static_cast<std::size_t>(index);
    if (!std::isnan((*out)[i])) {
      return Unprocessable("state feature '" + schema.state[i].name + "' is given twice", at);
    }
    const Json* value = &*it;
    if (value->is_object() && form == ExperienceForm::kRequest) {
      BBLIB_RETURN_IF_ERROR(CheckKeys(*value, at, {"value"}));
      BBLIB_ASSIGN_OR_RETURN(value, Member(*value, "value", at));
      at = Pointer(at, "value");
    }
    BBLIB_ASSIGN_OR_RETURN((*out)[i], AsNumber(*value, at));
  }
  return Status::Ok();
}

Status DecodePerformance(const Json& body, const std::string& field, const Schema& schema,
                         ExperienceForm form, std::vector<PerformanceValue>* out) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, field));
  out->assign(schema.performance.size(), PerformanceValue{});
  std::vector<bool> seen(schema.performance.size(), false);
  for (auto it = body.begin(); it != body.end(); ++it) {
    std::string at = Pointer(field, it.key());
    int index = FindFeature(schema.performance, it.key(),
                            [&](const std::string& k) { return schema.FindPerformance(k); });
    if (index < 0) return Unprocessable("unknown performance feature '" + it.key() + "'", at);
    auto i = static_cast<std::size_t>(index);
    if (seen[i]) {
      return Unprocessable(
          "performance feature '" + schema.performance[i].name + "' is given twice", at);
    }
    seen[i] = true;
    PerformanceValue& value = (*out)[i];
    if (it->is_object()) {
      BBLIB_RETURN_IF_ERROR(CheckKeys(*it, at, {"mean", "std"}));
      BBLIB_ASSIGN_OR_RETURN(value.mean, GetNumber(*it, "mean", at));
      BBLIB_RETURN_IF_ERROR(GetOptionalNumber(*it, "std", at, &value.std));
    } else if (form == ExperienceForm::kRequest) {
      // A plain number is {"mean": x, "std": 0} (SPEC section 5).
      BBLIB_ASSIGN_OR_RETURN(value.mean, AsNumber(*it, at));
      value.std = 0;
    } else {
      return InvalidArgument(
          std::string("expected an object {\"mean\", \"std\"}, got ") + JsonTypeName(*it), at);
    }
  }
  return Status::Ok();
}

Result<Outcome> DecodeOutcome(const Json& body, const std::string& base) {
  std::string outcome = "ok";
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "outcome", base, &outcome));
  if (outcome == "ok") return Outcome::kOk;
  if (outcome == "failure") return Outcome::kFailure;
  return Unprocessable("unknown outcome '" + outcome + "' (known: ok, failure)",
                       Pointer(base, "outcome"));
}

}  // namespace

Result<ExperienceBody> DecodeExperience(const Json& body, const std::string& base,
                                        const Schema& schema, ExperienceForm form,
                                        const ReadOptions& options) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  bool library = form == ExperienceForm::kLibrary;
  if (library) {
    BBLIB_RETURN_IF_ERROR(CheckKeys(body, base,
                                    {"experience_id", "origin", "committed_at_ms", "configuration",
                                     "setup", "source", "outcome", "state", "performance"}));
  } else {
    BBLIB_RETURN_IF_ERROR(CheckKeys(
        body, base,
        {"experience_id", "configuration", "setup", "source", "outcome", "state", "performance"}));
  }
  ExperienceBody out;
  Experience& e = out.experience;
  BBLIB_ASSIGN_OR_RETURN(e.experience_id, GetString(body, "experience_id", base, options));
  BBLIB_ASSIGN_OR_RETURN(const Json* configuration, Member(body, "configuration", base));
  if (configuration->is_object() && !library) {
    InlineConfiguration inline_configuration;
    BBLIB_ASSIGN_OR_RETURN(inline_configuration.configuration,
                           DecodeConfiguration(*configuration, Pointer(base, "configuration"),
                                               options, &inline_configuration.definitions));
    e.configuration = inline_configuration.configuration.name;
    out.inline_configuration = std::move(inline_configuration);
  } else {
    BBLIB_ASSIGN_OR_RETURN(e.configuration,
                           AsString(*configuration, Pointer(base, "configuration"), options));
  }
  BBLIB_ASSIGN_OR_RETURN(e.setup, GetString(body, "setup", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "source", base, &e.source, options));
  BBLIB_ASSIGN_OR_RETURN(e.outcome, DecodeOutcome(body, base));
  if (library) {
    BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "origin", base, &e.origin, options));
    BBLIB_RETURN_IF_ERROR(GetOptionalInteger(body, "committed_at_ms", base, 0,
                                             std::numeric_limits<std::int64_t>::max(),
                                             &e.committed_at_ms));
  }
  BBLIB_ASSIGN_OR_RETURN(const Json* state, Member(body, "state", base));
  BBLIB_RETURN_IF_ERROR(DecodeState(*state, Pointer(base, "state"), schema, form, &e.state));
  BBLIB_ASSIGN_OR_RETURN(const Json* performance, Member(body, "performance", base));
  BBLIB_RETURN_IF_ERROR(
      DecodePerformance(*performance, Pointer(base, "performance"), schema, form, &e.performance));
  Status valid = e.Validate(schema, /*require_complete=*/!library);
  if (!valid.ok()) {
    auto field = valid.details().find("field");
    std::string inner = field == valid.details().end() ? "" : field->second;
    return Status(valid.code(), valid.message(), {{"field", base + inner}});
  }
  return out;
}

Json EncodeExperience(const Experience& e, const Schema& schema, ExperienceForm form) {
  Json out = Json::object();
  out["experience_id"] = e.experience_id;
  out["configuration"] = e.configuration;
  out["setup"] = e.setup;
  out["source"] = e.source;
  out["outcome"] = OutcomeName(e.outcome);
  if (form == ExperienceForm::kLibrary) {
    out["origin"] = e.origin;
    out["committed_at_ms"] = e.committed_at_ms;
  }
  Json state = Json::object();
  for (std::size_t i = 0; i < e.state.size() && i < schema.state.size(); ++i) {
    if (!std::isnan(e.state[i])) state[schema.state[i].name] = e.state[i];
  }
  Json performance = Json::object();
  for (std::size_t i = 0; i < e.performance.size() && i < schema.performance.size(); ++i) {
    const PerformanceValue& value = e.performance[i];
    if (std::isnan(value.mean)) continue;
    Json j = {{"mean", value.mean}};
    if (!std::isnan(value.std)) j["std"] = value.std;
    performance[schema.performance[i].name] = std::move(j);
  }
  out["state"] = std::move(state);
  out["performance"] = std::move(performance);
  return out;
}

}  // namespace protocol

Result<ExperienceBatch> DecodeExperiencesJson(std::string_view text, const Schema& schema) {
  std::optional<ExperienceBatch> fast = DecodeExperiencesFast(text, schema);
  if (fast) return std::move(*fast);
  return DecodeExperiencesJsonTree(text, schema);
}

Result<ExperienceBatch> DecodeExperiencesJsonTree(std::string_view text, const Schema& schema) {
  using protocol::Json;
  BBLIB_ASSIGN_OR_RETURN(Json body, protocol::ParseJson(text));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, ""));
  ExperienceBatch out;
  if (!body.contains("experiences")) {
    BBLIB_ASSIGN_OR_RETURN(
        ExperienceBody item,
        protocol::DecodeExperience(body, "", schema, protocol::ExperienceForm::kRequest, {}));
    out.items.push_back(std::move(item));
    return out;
  }
  out.batch = true;
  BBLIB_RETURN_IF_ERROR(protocol::CheckKeys(body, "", {"experiences"}));
  const Json& list = body["experiences"];
  BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(list, "/experiences", kMaxExperienceBatch));
  out.items.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    auto item = protocol::DecodeExperience(list[i], protocol::Pointer("/experiences", i), schema,
                                           protocol::ExperienceForm::kRequest, {});
    if (!item.ok()) {
      const Status& s = item.status();
      // A bad element refuses the batch with 422 naming it (SPEC section 5).
      StatusCode code =
          s.code() == StatusCode::kInvalidArgument ? StatusCode::kUnprocessable : s.code();
      return Status(code, "experience " + std::to_string(i) + ": " + s.message(), s.details())
          .With("index", std::to_string(i));
    }
    out.items.push_back(std::move(item).value());
  }
  return out;
}

std::string EncodeExperienceJson(const Experience& experience, const Schema& schema) {
  return protocol::DumpJson(
      protocol::EncodeExperience(experience, schema, protocol::ExperienceForm::kRequest));
}

std::string EncodeExperienceBatchJson(const std::vector<Experience>& experiences,
                                      const Schema& schema) {
  protocol::Json list = protocol::Json::array();
  for (const auto& e : experiences) {
    list.push_back(protocol::EncodeExperience(e, schema, protocol::ExperienceForm::kRequest));
  }
  return protocol::DumpJson(protocol::Json{{"experiences", std::move(list)}});
}

}  // namespace bblib
