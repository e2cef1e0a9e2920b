// Encoders of what the server answers: evaluations, counts, the store's reports, error bodies.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/canonical.h"
#include "protocol/codec_tree.h"
#include "protocol/json_writer.h"

namespace bblib {
namespace protocol {

Json EncodeContext(const Context& context, const Schema& schema) {
  Json out = Json::object();
  for (std::size_t i = 0; i < schema.state.size(); ++i) {
    if (context.Has(i)) out[schema.state[i].name] = context.Value(schema, i);
  }
  return out;
}

Json EncodeEvaluation(const EvaluationRecord& record, const Schema& schema) {
  Json out = Json::object();
  out["configuration"] = record.configuration;
  out["configuration_hash"] = record.configuration_hash;
  out["setup"] = record.setup;
  out["context"] = EncodeContext(record.context, schema);
  out["n"] = record.stats.n;
  out["failures"] = record.stats.failures;
  Json performance = Json::object();
  for (std::size_t i = 0; i < record.stats.features.size() && i < schema.performance.size(); ++i) {
    const FeatureStats& f = record.stats.features[i];
    if (f.empty()) continue;
    // The std over evaluations is sqrt(m2 / n) (SPEC section 2).
    Json j = {
        {"mean", f.mean}, {"std", f.Std()}, {"unit", schema.performance[i].unit}, {"n", f.count}};
    if (f.cycle_count > 0) j["cycle_std"] = f.cycle_mean;
    performance[schema.performance[i].name] = std::move(j);
  }
  out["performance"] = std::move(performance);
  return out;
}

Json EncodeCounts(const Counts& counts) {
  return {{"behaviors", counts.behaviors},     {"configurations", counts.configurations},
          {"contexts", counts.contexts},       {"evaluations", counts.evaluations},
          {"experiences", counts.experiences}, {"aggregates", counts.aggregates},
          {"failures", counts.failures}};
}

namespace {

Json EncodeEvaluationList(const std::vector<EvaluationRecord>& records, const Schema& schema) {
  Json out = Json::array();
  for (const auto& record : records) out.push_back(EncodeEvaluation(record, schema));
  return out;
}

}  // namespace
}  // namespace protocol

std::string EncodeEvaluationJson(const EvaluationRecord& record, const Schema& schema) {
  return protocol::DumpJson(protocol::EncodeEvaluation(record, schema));
}

std::string EncodeEvaluationsJson(const std::vector<EvaluationRecord>& records,
                                  const Schema& schema) {
  return protocol::DumpJson(protocol::EncodeEvaluationList(records, schema));
}

std::string EncodeCountsJson(const Counts& counts) {
  return protocol::DumpJson(protocol::EncodeCounts(counts));
}

namespace protocol {
namespace {

// Feature indexes in the byte order of their names (the tree encoder's sorted keys); the names
// are compared where they are (no copies: this runs on every ingest answer).
template <typename Feature>
std::vector<std::size_t> ByName(const std::vector<Feature>& features) {
  std::vector<std::size_t> order(features.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return features[a].name < features[b].name; });
  return order;
}

// EncodeEvaluation's output written by the streaming writer (keys in sorted order).
void WriteEvaluation(JsonWriter& out, const EvaluationRecord& record, const Schema& schema,
                     const std::vector<std::size_t>& state_order,
                     const std::vector<std::size_t>& performance_order) {
  out.BeginObject();
  out.Key("configuration").String(record.configuration);
  out.Key("configuration_hash").String(record.configuration_hash);
  out.Key("context").BeginObject();
  for (std::size_t i : state_order) {
    if (record.context.Has(i)) out.Key(schema.state[i].name).Value(record.context.Value(schema, i));
  }
  out.EndObject();
  out.Key("failures").Int(record.stats.failures);
  out.Key("n").Int(record.stats.n);
  out.Key("performance").BeginObject();
  for (std::size_t i : performance_order) {
    if (i >= record.stats.features.size()) continue;
    const FeatureStats& f = record.stats.features[i];
    if (f.empty()) continue;
    out.Key(schema.performance[i].name).BeginObject();
    if (f.cycle_count > 0) out.Key("cycle_std").Value(f.cycle_mean);
    // The std over evaluations is sqrt(m2 / n) (SPEC section 2).
    out.Key("mean").Value(f.mean).Key("n").Int(f.count).Key("std").Value(f.Std());
    out.Key("unit").String(schema.performance[i].unit);
    out.EndObject();
  }
  out.EndObject();
  out.Key("setup").String(record.setup);
  out.EndObject();
}

}  // namespace
}  // namespace protocol

// On every ingest request's answer: the streaming writer (json_writer.h) writes what the tree
// encoder would, without building a tree.
std::string EncodeRecordReportJson(std::int64_t stored, std::int64_t duplicates,
                                   const std::vector<EvaluationRecord>& evaluations,
                                   const Schema& schema) {
  const auto state_order = protocol::ByName(schema.state);
  const auto performance_order = protocol::ByName(schema.performance);
  protocol::JsonWriter out(512 + 768 * evaluations.size());
  out.BeginObject().Key("duplicates").Int(duplicates).Key("evaluations").BeginArray();
  for (const auto& record : evaluations) {
    protocol::WriteEvaluation(out, record, schema, state_order, performance_order);
  }
  out.EndArray().Key("stored").Int(stored).EndObject();
  return out.Take();
}

std::string EncodeApplyReportJson(const ApplyReportFields& fields,
                                  const std::vector<EvaluationRecord>& evaluations,
                                  const Schema& schema) {
  protocol::Json out = {{"behaviors_added", fields.behaviors_added},
                        {"configurations_added", fields.configurations_added},
                        {"contexts_added", fields.contexts_added},
                        {"evaluations_added", fields.evaluations_added},
                        {"experiences_added", fields.experiences_added},
                        {"aggregates_added", fields.aggregates_added},
                        {"duplicates", fields.duplicates},
                        {"renames", fields.renames},
                        {"evaluations", protocol::EncodeEvaluationList(evaluations, schema)}};
  return protocol::DumpJson(out);
}

std::string EncodeForgetReportJson(std::int64_t experiences_removed,
                                   std::int64_t aggregates_removed,
                                   std::int64_t evaluations_recomputed,
                                   std::int64_t evaluations_removed,
                                   const std::vector<EvaluationRecord>& evaluations,
                                   const Schema& schema) {
  protocol::Json out = {{"experiences_removed", experiences_removed},
                        {"aggregates_removed", aggregates_removed},
                        {"evaluations_recomputed", evaluations_recomputed},
                        {"evaluations_removed", evaluations_removed},
                        {"evaluations", protocol::EncodeEvaluationList(evaluations, schema)}};
  return protocol::DumpJson(out);
}

std::string EncodeErrorJson(const Status& status) {
  protocol::Json details = protocol::Json::object();
  for (const auto& [key, value] : status.details()) details[key] = value;
  protocol::Json out = {{"error",
                         {{"code", StatusCodeName(status.code())},
                          {"message", status.message()},
                          {"details", std::move(details)}}}};
  return protocol::DumpJson(out);
}

std::string ComposeJsonObject(const std::vector<std::pair<std::string, std::string>>& members) {
  std::vector<std::pair<std::string, std::string>> sorted = members;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out = "{";
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (i > 0) out += ",";
    out += JsonQuote(sorted[i].first) + ":" + sorted[i].second;
  }
  return out + "}";
}

std::string ComposeJsonArray(const std::vector<std::string>& raw_items) {
  std::string out = "[";
  for (std::size_t i = 0; i < raw_items.size(); ++i) {
    if (i > 0) out += ",";
    out += raw_items[i];
  }
  return out + "]";
}

}  // namespace bblib
