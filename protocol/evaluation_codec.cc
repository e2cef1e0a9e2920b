// Encoders of what the server answers: evaluations, counts, the store's reports, error bodies.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cmath>
#include <string>
#include <utility>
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

// A schema's key text for the record report, made once per thread for the last schema seen
// (an ingest answer is encoded for the same schema again and again): the features in the byte
// order of their names (the tree encoder's sorted keys) with each name already quoted and
// followed by ':' (`"velocity_x":`), and each unit quoted. It is used only when the names and
// units are those it was made from (compared every time: a schema may be freed and another
// allocated at its address), so it never depends on the schema's identity.
class ReportKeys {
 public:
  struct Key {
    std::size_t index;
    std::string quoted;  // "name":
    std::string unit;    // "unit"
  };
  void Update(const Schema& schema) {
    if (Same(schema.state, state_) && Same(schema.performance, performance_)) return;
    state_ = Make(schema.state);
    performance_ = Make(schema.performance);
  }
  const std::vector<Key>& state() const { return state_.keys; }
  const std::vector<Key>& performance() const { return performance_.keys; }

 private:
  struct Made {
    std::vector<Key> keys;
    std::vector<std::pair<std::string, std::string>> from;  // each feature's name and unit
  };
  template <typename Feature>
  static bool Same(const std::vector<Feature>& features, const Made& made) {
    if (features.size() != made.from.size()) return false;
    for (std::size_t i = 0; i < features.size(); ++i) {
      if (features[i].name != made.from[i].first || features[i].unit != made.from[i].second) {
        return false;
      }
    }
    return true;
  }
  template <typename Feature>
  static Made Make(const std::vector<Feature>& features) {
    Made made;
    for (std::size_t i = 0; i < features.size(); ++i) {
      Key key{i, {}, {}};
      AppendJsonString(key.quoted, features[i].name);
      key.quoted.push_back(':');
      AppendJsonString(key.unit, features[i].unit);
      made.keys.push_back(std::move(key));
      made.from.emplace_back(features[i].name, features[i].unit);
    }
    std::sort(made.keys.begin(), made.keys.end(), [&](const Key& a, const Key& b) {
      return features[a.index].name < features[b.index].name;
    });
    return made;
  }
  Made state_, performance_;
};

void AppendInteger(std::string& out, std::int64_t value) {
  char text[24];
  auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  (void)error;  // 24 characters hold any int64
  out.append(text, end);
}

// EncodeEvaluation's output (keys in sorted order), written straight into `out`.
void AppendEvaluation(std::string& out, const EvaluationRecord& record, const Schema& schema,
                      const ReportKeys& keys) {
  out += "{\"configuration\":";
  AppendJsonString(out, record.configuration);
  out += ",\"configuration_hash\":";
  AppendJsonString(out, record.configuration_hash);
  out += ",\"context\":{";
  bool first = true;
  for (const auto& key : keys.state()) {
    if (!record.context.Has(key.index)) continue;
    if (!first) out.push_back(',');
    first = false;
    out += key.quoted;
    AppendJsonNumber(out, record.context.Value(schema, key.index));
  }
  out += "},\"failures\":";
  AppendInteger(out, record.stats.failures);
  out += ",\"n\":";
  AppendInteger(out, record.stats.n);
  out += ",\"performance\":{";
  first = true;
  for (const auto& key : keys.performance()) {
    if (key.index >= record.stats.features.size()) continue;
    const FeatureStats& f = record.stats.features[key.index];
    if (f.empty()) continue;
    if (!first) out.push_back(',');
    first = false;
    out += key.quoted;
    out.push_back('{');
    if (f.cycle_count > 0) {
      out += "\"cycle_std\":";
      AppendJsonNumber(out, f.cycle_mean);
      out.push_back(',');
    }
    // The std over evaluations is sqrt(m2 / n) (SPEC section 2).
    out += "\"mean\":";
    AppendJsonNumber(out, f.mean);
    out += ",\"n\":";
    AppendInteger(out, f.count);
    out += ",\"std\":";
    AppendJsonNumber(out, f.Std());
    out += ",\"unit\":";
    out += key.unit;
    out.push_back('}');
  }
  out += "},\"setup\":";
  AppendJsonString(out, record.setup);
  out.push_back('}');
}

}  // namespace
}  // namespace protocol

// On every ingest request's answer: the text the tree encoder would make, appended straight
// into one string (no tree, no JsonWriter state per value, the keys' text made once per
// schema). ReportJsonTest.RecordReportEqualsTheTreeEncoder compares the two.
std::string EncodeRecordReportJson(std::int64_t stored, std::int64_t duplicates,
                                   const std::vector<EvaluationRecord>& evaluations,
                                   const Schema& schema) {
  thread_local protocol::ReportKeys keys;
  keys.Update(schema);
  std::string out;
  out.reserve(64 + 1024 * evaluations.size());
  out += "{\"duplicates\":";
  protocol::AppendInteger(out, duplicates);
  out += ",\"evaluations\":[";
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    if (i > 0) out.push_back(',');
    protocol::AppendEvaluation(out, evaluations[i], schema, keys);
  }
  out += "],\"stored\":";
  protocol::AppendInteger(out, stored);
  out.push_back('}');
  return out;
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
