// The client side of the HTTP API's JSON (SPEC section 5): decoders of what the server answers
// (health, case base lists, put reports, behavior and configuration lists, record, forget and
// import reports, evaluation pages, the error body) and the encoder of an experience batch with
// inline configurations. clients/cpp uses them; the server's encoders are in json_codec.h.
//
// The answer structs hold core types only. Evaluations are read back from their encoded form:
// context bin centers become bins again, and each performance feature's statistics are rebuilt
// as FeatureStats::FromAggregate(n, mean, std, cycle_std) (the wire form does not carry the
// cycle-std count, so `cycle_count` is n when "cycle_std" is present and 0 otherwise).
// Decoding follows json_tree.h: malformed JSON and wrong types are kInvalidArgument, unknown
// feature names kUnprocessable, each naming the field as a JSON pointer in details "field";
// unknown members are ignored (a newer server may add some). No exception leaves these
// functions. Thread-safe (pure functions).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/counts.h"
#include "core/evaluation.h"
#include "core/experience.h"
#include "core/schema.h"
#include "core/status.h"
#include "protocol/json_codec.h"

namespace bblib {

// GET /v1/health: {"status", "library", "schema_version", "casebases": {name: counts}}.
struct HealthReply {
  std::string uuid;
  int schema_version = 0;
  std::vector<std::pair<std::string, Counts>> casebases;  // in name order
};
Result<HealthReply> DecodeHealthJson(std::string_view text);

// GET /v1/casebases: {"casebases": [{"name", "counts"}]}.
Result<std::vector<std::pair<std::string, Counts>>> DecodeCaseBaseListJson(std::string_view text);

// GET /v1/casebases/{cb}: {"schema", "counts"}.
struct CaseBaseReply {
  Schema schema;
  Counts counts;
};
Result<CaseBaseReply> DecodeCaseBaseJson(std::string_view text);

// POST .../behaviors and .../configurations: {"name", "hash", "created"}.
struct PutReply {
  std::string name;
  std::string hash;
  bool created = false;
};
Result<PutReply> DecodePutReplyJson(std::string_view text);

// GET .../behaviors: {"behaviors": [...]}; GET .../configurations: {"configurations": [...]}.
Result<std::vector<Behavior>> DecodeBehaviorListJson(std::string_view text);
Result<std::vector<ConfigurationSpec>> DecodeConfigurationListJson(std::string_view text);

// One evaluation as EncodeEvaluationJson writes it.
Result<EvaluationRecord> DecodeEvaluationJson(std::string_view text, const Schema& schema);

// POST .../experiences: {"stored", "duplicates", "evaluations"}.
struct RecordReply {
  std::int64_t stored = 0;
  std::int64_t duplicates = 0;
  std::vector<EvaluationRecord> evaluations;
};
Result<RecordReply> DecodeRecordReplyJson(std::string_view text, const Schema& schema);

// GET .../evaluations: {"evaluations", "offset", "limit", "next_offset"?}.
struct EvaluationPageReply {
  std::vector<EvaluationRecord> evaluations;
  std::int64_t offset = 0;
  std::int64_t limit = 0;
  std::int64_t next_offset = -1;  // -1: this is the last page
};
Result<EvaluationPageReply> DecodeEvaluationPageJson(std::string_view text, const Schema& schema);

// DELETE .../experiences?source=: {"experiences_removed", "aggregates_removed",
// "evaluations_recomputed", "evaluations_removed", "evaluations"}.
struct ForgetReply {
  std::int64_t experiences_removed = 0;
  std::int64_t aggregates_removed = 0;
  std::int64_t evaluations_recomputed = 0;
  std::int64_t evaluations_removed = 0;
  std::vector<EvaluationRecord> evaluations;
};
Result<ForgetReply> DecodeForgetReplyJson(std::string_view text, const Schema& schema);

// POST .../import: ApplyReportFields plus "evaluations".
struct ApplyReply {
  ApplyReportFields fields;
  std::vector<EvaluationRecord> evaluations;
};
Result<ApplyReply> DecodeApplyReplyJson(std::string_view text, const Schema& schema);

// The one error body {"error": {"code", "message", "details": {key: string}}}.
struct ErrorReply {
  std::string code;
  std::string message;
  std::map<std::string, std::string> details;
};
Result<ErrorReply> DecodeErrorJson(std::string_view text);

// {"experiences": [...]} in the request form; the first experience naming a configuration of
// `inline_configurations` carries it inline ({...configuration, "definitions": [behaviors]}),
// the others name it.
std::string EncodeExperienceBatchWithInlineJson(
    const std::vector<Experience>& experiences, const Schema& schema,
    const std::vector<InlineConfiguration>& inline_configurations);

}  // namespace bblib
