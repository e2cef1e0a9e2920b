// The JSON bodies of the HTTP API (SPEC section 5) as text: decoders for what clients send and
// encoders for what the server answers (and clients send). Decoding is strict and safe: nesting
// is capped while parsing, numbers must be finite, integers are range-checked, unknown fields
// and wrong types are kInvalidArgument (HTTP 400), schema breaches and unknown names are
// kUnprocessable (422); each error names the field as a JSON pointer in details "field" (batch
// errors also carry "index"). No exception leaves these functions. Encoders are deterministic
// (sorted keys, shortest round-trip numbers). Thread-safe (pure functions).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/counts.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib {

// At most this many experiences in one {"experiences": [...]} batch (kTooLarge beyond).
inline constexpr std::size_t kMaxExperienceBatch = 10000;

// POST /v1/casebases: {"name", "state_features": [...], "performance_features": [...],
// "parameters": [...]}; the schema is validated (Schema::Validate).
Result<Schema> DecodeSchemaJson(std::string_view text);
std::string EncodeSchemaJson(const Schema& schema);

// POST .../behaviors: {"name", "type": "parameter", "parameters": {nested}} or
// {"name", "type": "graph", "graph": {Bagel graph, either dialect}}; optional "aliases".
// Validated (Behavior::Validate); the encoder adds "hash".
Result<Behavior> DecodeBehaviorJson(std::string_view text);
std::string EncodeBehaviorJson(const Behavior& behavior);
std::string EncodeBehaviorsJson(const std::vector<Behavior>& behaviors);  // a JSON array

// POST .../configurations: {"name", "topology": name|null, "merge_type", "behaviors":
// {name: weight}}; optional "aliases". Validated (ConfigurationSpec::Validate).
Result<ConfigurationSpec> DecodeConfigurationJson(std::string_view text);
std::string EncodeConfigurationJson(const ConfigurationSpec& configuration);
std::string EncodeConfigurationsJson(const std::vector<ConfigurationSpec>& configurations);

// An experience's configuration given inline: the configuration and its "definitions".
struct InlineConfiguration {
  ConfigurationSpec configuration;
  std::vector<Behavior> definitions;
};

struct ExperienceBody {
  Experience experience;  // experience.configuration names the (inline) configuration
  std::optional<InlineConfiguration> inline_configuration;
};

struct ExperienceBatch {
  bool batch = false;  // the body was {"experiences": [...]}
  std::vector<ExperienceBody> items;
};

// POST .../experiences: one experience or {"experiences": [...]} (1..kMaxExperienceBatch).
// Every schema feature is required; state values are numbers or {"value": x}; performance values
// numbers (std 0) or {"mean": x, "std": s} (std optional); outcome "ok" (default) or "failure".
// Plain bodies (ASCII strings without escapes, named configurations) are read straight from the
// text; every other body, and every error, goes through the JSON tree (same results either way).
Result<ExperienceBatch> DecodeExperiencesJson(std::string_view text, const Schema& schema);
// The two ways of DecodeExperiencesJson, for tests: the direct reading (experience_codec_fast.cc;
// nullopt when the body is not one it takes, valid or not), and the tree decoder alone.
std::optional<ExperienceBatch> DecodeExperiencesFast(std::string_view text, const Schema& schema);
Result<ExperienceBatch> DecodeExperiencesJsonTree(std::string_view text, const Schema& schema);
// One experience in the request form (what a client posts).
std::string EncodeExperienceJson(const Experience& experience, const Schema& schema);
// Experiences as {"experiences": [...]}.
std::string EncodeExperienceBatchJson(const std::vector<Experience>& experiences,
                                      const Schema& schema);

// {"configuration", "configuration_hash", "setup", "context": {feature: bin center}, "n",
// "failures", "performance": {feature: {"mean", "std", "cycle_std", "unit", "n"}}}.
std::string EncodeEvaluationJson(const EvaluationRecord& record, const Schema& schema);
std::string EncodeEvaluationsJson(const std::vector<EvaluationRecord>& records,
                                  const Schema& schema);

std::string EncodeCountsJson(const Counts& counts);

// The store's reports (storage/store.h, which protocol/ may not include): the encoders take the
// fields; the templates below accept the report structs themselves.
std::string EncodeRecordReportJson(std::int64_t stored, std::int64_t duplicates,
                                   const std::vector<EvaluationRecord>& evaluations,
                                   const Schema& schema);
struct ApplyReportFields {
  std::int64_t behaviors_added = 0;
  std::int64_t configurations_added = 0;
  std::int64_t contexts_added = 0;
  std::int64_t evaluations_added = 0;
  std::int64_t experiences_added = 0;
  std::int64_t aggregates_added = 0;
  std::int64_t duplicates = 0;
  std::vector<std::string> renames;
};
std::string EncodeApplyReportJson(const ApplyReportFields& fields,
                                  const std::vector<EvaluationRecord>& evaluations,
                                  const Schema& schema);
std::string EncodeForgetReportJson(std::int64_t experiences_removed,
                                   std::int64_t aggregates_removed,
                                   std::int64_t evaluations_recomputed,
                                   std::int64_t evaluations_removed,
                                   const std::vector<EvaluationRecord>& evaluations,
                                   const Schema& schema);

// {"evaluations": [...], "stored", "duplicates"} from a RecordReport.
template <typename Report>
std::string EncodeRecordReport(const Report& report, const Schema& schema) {
  return EncodeRecordReportJson(report.stored, report.duplicates, report.evaluations, schema);
}
// {"behaviors_added", ..., "duplicates", "renames": [...], "evaluations": [...]} (ApplyReport).
template <typename Report>
std::string EncodeApplyReport(const Report& report, const Schema& schema) {
  ApplyReportFields fields{report.behaviors_added,   report.configurations_added,
                           report.contexts_added,    report.evaluations_added,
                           report.experiences_added, report.aggregates_added,
                           report.duplicates,        report.renames};
  return EncodeApplyReportJson(fields, report.evaluations, schema);
}
// {"experiences_removed", "aggregates_removed", "evaluations_recomputed", "evaluations_removed",
// "evaluations": [...]} (ForgetReport).
template <typename Report>
std::string EncodeForgetReport(const Report& report, const Schema& schema) {
  return EncodeForgetReportJson(report.experiences_removed, report.aggregates_removed,
                                report.evaluations_recomputed, report.evaluations_removed,
                                report.evaluations, schema);
}

// {"error": {"code": StatusCodeName, "message", "details": {...}}} (an ok status gives code "ok").
std::string EncodeErrorJson(const Status& status);

// Composes JSON text from already-encoded members: {"a": <raw>, ...} (keys sorted) and [...].
std::string ComposeJsonObject(const std::vector<std::pair<std::string, std::string>>& members);
std::string ComposeJsonArray(const std::vector<std::string>& raw_items);

}  // namespace bblib
