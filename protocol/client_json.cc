// The client-side decoders of the server's answers and the inline experience batch encoder
// (protocol/client_json.h).
#include "protocol/client_json.h"

#include <cmath>
#include <limits>
#include <set>

#include "protocol/codec_tree.h"
#include "protocol/json_tree.h"

namespace bblib {
namespace {

using protocol::Json;
using protocol::Pointer;

constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
constexpr std::size_t kMaxItems = 10'000'000;

Result<std::int64_t> GetCount(const Json& object, std::string_view key, const std::string& base) {
  BBLIB_ASSIGN_OR_RETURN(const Json* value, protocol::Member(object, key, base));
  return protocol::AsInteger(*value, Pointer(base, key), 0, kMaxCount);
}

Result<Counts> DecodeCounts(const Json& body, const std::string& base) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, base));
  Counts c;
  BBLIB_ASSIGN_OR_RETURN(c.behaviors, GetCount(body, "behaviors", base));
  BBLIB_ASSIGN_OR_RETURN(c.configurations, GetCount(body, "configurations", base));
  BBLIB_ASSIGN_OR_RETURN(c.contexts, GetCount(body, "contexts", base));
  BBLIB_ASSIGN_OR_RETURN(c.evaluations, GetCount(body, "evaluations", base));
  BBLIB_ASSIGN_OR_RETURN(c.experiences, GetCount(body, "experiences", base));
  BBLIB_ASSIGN_OR_RETURN(c.aggregates, GetCount(body, "aggregates", base));
  BBLIB_ASSIGN_OR_RETURN(c.failures, GetCount(body, "failures", base));
  return c;
}

// The inverse of protocol::EncodeEvaluation (see the header for what cannot be recovered).
Result<EvaluationRecord> DecodeEvaluation(const Json& body, const std::string& base,
                                          const Schema& schema) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, base));
  EvaluationRecord record;
  BBLIB_ASSIGN_OR_RETURN(record.configuration, protocol::GetString(body, "configuration", base));
  BBLIB_ASSIGN_OR_RETURN(record.configuration_hash,
                         protocol::GetString(body, "configuration_hash", base));
  BBLIB_ASSIGN_OR_RETURN(record.setup, protocol::GetString(body, "setup", base));
  BBLIB_ASSIGN_OR_RETURN(record.stats.n, GetCount(body, "n", base));
  BBLIB_ASSIGN_OR_RETURN(record.stats.failures, GetCount(body, "failures", base));
  // Context: bin centers by feature name.
  std::string at = Pointer(base, "context");
  BBLIB_ASSIGN_OR_RETURN(const Json* context, protocol::Member(body, "context", base));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*context, at));
  record.context.bins.assign(schema.state.size(), Context::kMissing);
  for (auto it = context->begin(); it != context->end(); ++it) {
    int index = schema.FindState(it.key());
    if (index < 0) {
      return Unprocessable("unknown state feature '" + it.key() + "'", Pointer(at, it.key()));
    }
    BBLIB_ASSIGN_OR_RETURN(double center, protocol::AsNumber(*it, Pointer(at, it.key())));
    record.context.bins[static_cast<std::size_t>(index)] = schema.state[index].Bin(center);
  }
  // Performance: {feature: {"mean", "std", "n", "cycle_std"?, "unit"}}.
  at = Pointer(base, "performance");
  BBLIB_ASSIGN_OR_RETURN(const Json* performance, protocol::Member(body, "performance", base));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*performance, at));
  record.stats.features.assign(schema.performance.size(), FeatureStats{});
  for (auto it = performance->begin(); it != performance->end(); ++it) {
    std::string fat = Pointer(at, it.key());
    int index = schema.FindPerformance(it.key());
    if (index < 0) return Unprocessable("unknown performance feature '" + it.key() + "'", fat);
    BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*it, fat));
    BBLIB_ASSIGN_OR_RETURN(std::int64_t n, GetCount(*it, "n", fat));
    BBLIB_ASSIGN_OR_RETURN(double mean, protocol::GetNumber(*it, "mean", fat));
    BBLIB_ASSIGN_OR_RETURN(double std, protocol::GetNumber(*it, "std", fat));
    double cycle_std = kAbsent;
    BBLIB_RETURN_IF_ERROR(protocol::GetOptionalNumber(*it, "cycle_std", fat, &cycle_std));
    // m2 = std^2 * n (std = sqrt(m2 / n), SPEC section 2).
    FeatureStats stats = FeatureStats::FromAggregate(n, mean, std, 0);
    if (std::isnan(cycle_std)) {
      stats.cycle_count = 0;
    } else {
      stats.cycle_mean = cycle_std;
    }
    record.stats.features[static_cast<std::size_t>(index)] = stats;
  }
  return record;
}

Result<std::vector<EvaluationRecord>> DecodeEvaluations(const Json& body, std::string_view key,
                                                        const Schema& schema) {
  std::string at = Pointer("", key);
  BBLIB_ASSIGN_OR_RETURN(const Json* list, protocol::Member(body, key, ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*list, at, kMaxItems));
  std::vector<EvaluationRecord> out;
  out.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(EvaluationRecord record,
                           DecodeEvaluation((*list)[i], Pointer(at, i), schema));
    out.push_back(std::move(record));
  }
  return out;
}

// Parses text that must be a JSON object.
Result<Json> ParseObject(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, protocol::ParseJson(text));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, ""));
  return body;
}

}  // namespace

Result<HealthReply> DecodeHealthJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  HealthReply out;
  BBLIB_ASSIGN_OR_RETURN(out.uuid, protocol::GetString(body, "library", ""));
  BBLIB_ASSIGN_OR_RETURN(const Json* version, protocol::Member(body, "schema_version", ""));
  BBLIB_ASSIGN_OR_RETURN(std::int64_t v, protocol::AsInteger(*version, "/schema_version", 0,
                                                            std::numeric_limits<int>::max()));
  out.schema_version = static_cast<int>(v);
  BBLIB_ASSIGN_OR_RETURN(const Json* casebases, protocol::Member(body, "casebases", ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*casebases, "/casebases"));
  for (auto it = casebases->begin(); it != casebases->end(); ++it) {
    BBLIB_ASSIGN_OR_RETURN(Counts counts, DecodeCounts(*it, Pointer("/casebases", it.key())));
    out.casebases.emplace_back(it.key(), counts);
  }
  return out;
}

Result<std::vector<std::pair<std::string, Counts>>> DecodeCaseBaseListJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  BBLIB_ASSIGN_OR_RETURN(const Json* list, protocol::Member(body, "casebases", ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*list, "/casebases", kMaxItems));
  std::vector<std::pair<std::string, Counts>> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    std::string at = Pointer("/casebases", i);
    BBLIB_ASSIGN_OR_RETURN(std::string name, protocol::GetString((*list)[i], "name", at));
    BBLIB_ASSIGN_OR_RETURN(const Json* counts, protocol::Member((*list)[i], "counts", at));
    BBLIB_ASSIGN_OR_RETURN(Counts decoded, DecodeCounts(*counts, Pointer(at, "counts")));
    out.emplace_back(std::move(name), decoded);
  }
  return out;
}

Result<CaseBaseReply> DecodeCaseBaseJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  CaseBaseReply out;
  BBLIB_ASSIGN_OR_RETURN(const Json* schema, protocol::Member(body, "schema", ""));
  BBLIB_ASSIGN_OR_RETURN(out.schema, protocol::DecodeSchema(*schema, "/schema", {}));
  BBLIB_ASSIGN_OR_RETURN(const Json* counts, protocol::Member(body, "counts", ""));
  BBLIB_ASSIGN_OR_RETURN(out.counts, DecodeCounts(*counts, "/counts"));
  return out;
}

Result<PutReply> DecodePutReplyJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  PutReply out;
  BBLIB_ASSIGN_OR_RETURN(out.name, protocol::GetString(body, "name", ""));
  BBLIB_ASSIGN_OR_RETURN(out.hash, protocol::GetString(body, "hash", ""));
  BBLIB_ASSIGN_OR_RETURN(const Json* created, protocol::Member(body, "created", ""));
  BBLIB_ASSIGN_OR_RETURN(out.created, protocol::AsBool(*created, "/created"));
  return out;
}

Result<std::vector<Behavior>> DecodeBehaviorListJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  BBLIB_ASSIGN_OR_RETURN(const Json* list, protocol::Member(body, "behaviors", ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*list, "/behaviors", kMaxItems));
  std::vector<Behavior> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(Behavior behavior,
                           protocol::DecodeBehavior((*list)[i], Pointer("/behaviors", i), {},
                                                    "behaviors"));
    out.push_back(std::move(behavior));
  }
  return out;
}

Result<std::vector<ConfigurationSpec>> DecodeConfigurationListJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  BBLIB_ASSIGN_OR_RETURN(const Json* list, protocol::Member(body, "configurations", ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*list, "/configurations", kMaxItems));
  std::vector<ConfigurationSpec> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec spec,
                           protocol::DecodeConfiguration((*list)[i], Pointer("/configurations", i),
                                                         {}, nullptr));
    out.push_back(std::move(spec));
  }
  return out;
}

Result<EvaluationRecord> DecodeEvaluationJson(std::string_view text, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, protocol::ParseJson(text));
  return DecodeEvaluation(body, "", schema);
}

Result<RecordReply> DecodeRecordReplyJson(std::string_view text, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  RecordReply out;
  BBLIB_ASSIGN_OR_RETURN(out.stored, GetCount(body, "stored", ""));
  BBLIB_ASSIGN_OR_RETURN(out.duplicates, GetCount(body, "duplicates", ""));
  BBLIB_ASSIGN_OR_RETURN(out.evaluations, DecodeEvaluations(body, "evaluations", schema));
  return out;
}

Result<EvaluationPageReply> DecodeEvaluationPageJson(std::string_view text, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  EvaluationPageReply out;
  BBLIB_ASSIGN_OR_RETURN(out.evaluations, DecodeEvaluations(body, "evaluations", schema));
  BBLIB_ASSIGN_OR_RETURN(out.offset, GetCount(body, "offset", ""));
  BBLIB_ASSIGN_OR_RETURN(out.limit, GetCount(body, "limit", ""));
  BBLIB_RETURN_IF_ERROR(
      protocol::GetOptionalInteger(body, "next_offset", "", 0, kMaxCount, &out.next_offset));
  return out;
}

Result<ForgetReply> DecodeForgetReplyJson(std::string_view text, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  ForgetReply out;
  BBLIB_ASSIGN_OR_RETURN(out.experiences_removed, GetCount(body, "experiences_removed", ""));
  BBLIB_ASSIGN_OR_RETURN(out.aggregates_removed, GetCount(body, "aggregates_removed", ""));
  BBLIB_ASSIGN_OR_RETURN(out.evaluations_recomputed, GetCount(body, "evaluations_recomputed", ""));
  BBLIB_ASSIGN_OR_RETURN(out.evaluations_removed, GetCount(body, "evaluations_removed", ""));
  BBLIB_ASSIGN_OR_RETURN(out.evaluations, DecodeEvaluations(body, "evaluations", schema));
  return out;
}

Result<ApplyReply> DecodeApplyReplyJson(std::string_view text, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  ApplyReply out;
  ApplyReportFields& f = out.fields;
  BBLIB_ASSIGN_OR_RETURN(f.behaviors_added, GetCount(body, "behaviors_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.configurations_added, GetCount(body, "configurations_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.contexts_added, GetCount(body, "contexts_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.evaluations_added, GetCount(body, "evaluations_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.experiences_added, GetCount(body, "experiences_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.aggregates_added, GetCount(body, "aggregates_added", ""));
  BBLIB_ASSIGN_OR_RETURN(f.duplicates, GetCount(body, "duplicates", ""));
  BBLIB_RETURN_IF_ERROR(protocol::GetOptionalStrings(body, "renames", "", &f.renames));
  BBLIB_ASSIGN_OR_RETURN(out.evaluations, DecodeEvaluations(body, "evaluations", schema));
  return out;
}

Result<ErrorReply> DecodeErrorJson(std::string_view text) {
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseObject(text));
  BBLIB_ASSIGN_OR_RETURN(const Json* error, protocol::Member(body, "error", ""));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*error, "/error"));
  ErrorReply out;
  BBLIB_ASSIGN_OR_RETURN(out.code, protocol::GetString(*error, "code", "/error"));
  BBLIB_ASSIGN_OR_RETURN(out.message, protocol::GetString(*error, "message", "/error"));
  if (const Json* details = protocol::OptionalMember(*error, "details")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*details, "/error/details"));
    for (auto it = details->begin(); it != details->end(); ++it) {
      BBLIB_ASSIGN_OR_RETURN(std::string value,
                             protocol::AsString(*it, Pointer("/error/details", it.key())));
      out.details.emplace(it.key(), std::move(value));
    }
  }
  return out;
}

std::string EncodeExperienceBatchWithInlineJson(
    const std::vector<Experience>& experiences, const Schema& schema,
    const std::vector<InlineConfiguration>& inline_configurations) {
  std::set<std::string> sent;
  Json list = Json::array();
  for (const auto& e : experiences) {
    Json item = protocol::EncodeExperience(e, schema, protocol::ExperienceForm::kRequest);
    if (!sent.count(e.configuration)) {
      for (const auto& definition : inline_configurations) {
        if (definition.configuration.name != e.configuration) continue;
        Json configuration = protocol::EncodeConfiguration(definition.configuration);
        Json behaviors = Json::array();
        for (const auto& b : definition.definitions) behaviors.push_back(protocol::EncodeBehavior(b));
        configuration["definitions"] = std::move(behaviors);
        item["configuration"] = std::move(configuration);
        sent.insert(e.configuration);
        break;
      }
    }
    list.push_back(std::move(item));
  }
  return protocol::DumpJson(Json{{"experiences", std::move(list)}});
}

}  // namespace bblib
