// EncodeAnswer (protocol/query_json.h): the answer written straight into one string. The
// answer's shape is fixed, so every comma is written where it belongs and every constant key is
// a literal (`"similarity":`, the bytes JsonWriter::Key writes for it); feature names are
// escaped once per answer, not once per use. Numbers and strings go through json_writer.h's
// AppendJsonNumber / AppendJsonString; a choice's parameters are written as the tree encoder
// (EncodeParameters + DumpJson) writes them, without the tree (protocol/parameter_writer.h), so
// the bytes are those of the JsonWriter encoder this replaces
// (tests/protocol/answer_writer_test.cc keeps that encoder and compares).
#include <algorithm>
#include <charconv>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "protocol/json_writer.h"
#include "protocol/parameter_writer.h"
#include "protocol/query_json.h"

namespace bblib {
namespace {

using protocol::AppendJsonNumber;
using protocol::AppendJsonString;
using protocol::AppendParameters;

// The features in ascending order of their names (a JSON object's key order), each with its
// key as written: the quoted, escaped name and the colon, all in one string.
struct SortedKeys {
  std::vector<std::size_t> order;
  std::string text;                // the keys, by feature index
  std::vector<std::size_t> start;  // key i is text[start[i], start[i + 1])

  std::string_view Key(std::size_t i) const {
    return std::string_view(text).substr(start[i], start[i + 1] - start[i]);
  }
};

template <typename Feature>
SortedKeys SortByName(const std::vector<Feature>& features) {
  SortedKeys out;
  out.order.resize(features.size());
  out.start.resize(features.size() + 1);
  std::size_t bytes = 0;
  for (const Feature& f : features) bytes += f.name.size() + 3;
  out.text.reserve(bytes);
  for (std::size_t i = 0; i < features.size(); ++i) {
    out.order[i] = i;
    out.start[i] = out.text.size();
    AppendJsonString(out.text, features[i].name);
    out.text.push_back(':');
  }
  out.start[features.size()] = out.text.size();
  std::sort(out.order.begin(), out.order.end(), [&](std::size_t a, std::size_t b) {
    return features[a].name < features[b].name;
  });
  return out;
}

// SortByName of a schema's features, kept per thread for the last schema seen: a query answer
// is encoded for the same schema again and again. The cache is used only when the names are
// those it was made from (compared each time: a schema may be freed and another allocated at
// its address), so it never depends on the schema's identity.
template <typename Feature>
class SortedKeysCache {
 public:
  const SortedKeys& Get(const std::vector<Feature>& features) {
    bool same = names_.size() == features.size();
    for (std::size_t i = 0; same && i < features.size(); ++i) same = names_[i] == features[i].name;
    if (!same) {
      keys_ = SortByName(features);
      names_.clear();
      for (const Feature& f : features) names_.push_back(f.name);
    }
    return keys_;
  }

 private:
  std::vector<std::string> names_;
  SortedKeys keys_;
};

// The text of each state feature's bin centers (AppendJsonNumber of BinCenter), made on first
// use and kept per thread while the state features are equal to those it was made for (every
// field compared on each answer, so it depends only on their content).
class BinCenterTexts {
 public:
  void Use(const std::vector<StateFeature>& features) {
    if (features_ == features) return;
    features_ = features;
    texts_.assign(features.size(), {});
  }
  void Append(std::string& out, std::size_t feature, int bin) {
    const StateFeature& f = features_[feature];
    if (bin < 0 || bin > f.MaxBin() || bin >= kMaxCachedBins) {
      AppendJsonNumber(out, f.BinCenter(bin));
      return;
    }
    std::vector<std::string>& texts = texts_[feature];
    if (texts.empty()) texts.resize(static_cast<std::size_t>(std::min(f.MaxBin(), kMaxCachedBins - 1)) + 1);
    std::string& text = texts[static_cast<std::size_t>(bin)];
    if (text.empty()) AppendJsonNumber(text, f.BinCenter(bin));
    out += text;
  }

 private:
  static constexpr int kMaxCachedBins = 4096;
  std::vector<StateFeature> features_;
  std::vector<std::vector<std::string>> texts_;  // per feature, per bin; empty: not made yet
};

void AppendInt(std::string& out, std::int64_t value) {
  char text[24];
  auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  (void)error;  // 24 characters hold any int64
  out.append(text, end);
}

// {name: {"contribution", "squared_error", "weight"}} in name order; a feature given twice
// keeps its last term.
void AppendTerms(std::string& out, const std::vector<ExplainTerm>& terms, const SortedKeys& keys) {
  std::vector<const ExplainTerm*> by_feature(keys.order.size(), nullptr);
  for (const ExplainTerm& t : terms) {
    if (t.feature < by_feature.size()) by_feature[t.feature] = &t;
  }
  out.push_back('{');
  bool first = true;
  for (std::size_t i : keys.order) {
    const ExplainTerm* t = by_feature[i];
    if (t == nullptr) continue;
    if (!first) out.push_back(',');
    first = false;
    out += keys.Key(i);
    out += "{\"contribution\":";
    AppendJsonNumber(out, t->contribution);
    out += ",\"squared_error\":";
    AppendJsonNumber(out, t->squared_error);
    out += ",\"weight\":";
    AppendJsonNumber(out, t->weight);
    out.push_back('}');
  }
  out.push_back('}');
}

void AppendCandidate(std::string& out, const Candidate& c, const SortedKeys& state,
                     BinCenterTexts& centers) {
  out += "{\"configuration\":";
  AppendJsonString(out, c.configuration);
  out += ",\"evaluation\":{\"context\":{";
  // Context::Has / Context::Value on the bins, without copying them into a Context.
  const std::vector<int>& bins = c.evaluation.context;
  bool first = true;
  for (std::size_t i : state.order) {
    if (i >= bins.size() || bins[i] < 0) continue;
    if (!first) out.push_back(',');
    first = false;
    out += state.Key(i);
    centers.Append(out, i, bins[i]);
  }
  out += "},\"failures\":";
  AppendInt(out, c.evaluation.failures);
  out += ",\"n\":";
  AppendInt(out, c.evaluation.n);
  out += ",\"setup\":";
  AppendJsonString(out, c.evaluation.setup);
  out += "},\"similarity\":";
  AppendJsonNumber(out, c.similarity);
  out += ",\"state_similarity\":";
  AppendJsonNumber(out, c.state_similarity);
  out += ",\"task_similarity\":";
  AppendJsonNumber(out, c.task_similarity);
  out.push_back('}');
}

void AppendChoice(std::string& out, const Choice& choice) {
  out.push_back('{');
  if (choice.configuration) {
    std::vector<std::pair<std::string, double>> behaviors(choice.behaviors);
    std::stable_sort(behaviors.begin(), behaviors.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    out += "\"behaviors\":{";
    bool first = true;
    for (std::size_t i = 0; i < behaviors.size(); ++i) {
      // A repeated name keeps its last weight, as an object assignment would.
      if (i + 1 < behaviors.size() && behaviors[i + 1].first == behaviors[i].first) continue;
      if (!first) out.push_back(',');
      first = false;
      AppendJsonString(out, behaviors[i].first);
      out.push_back(':');
      AppendJsonNumber(out, behaviors[i].second);
    }
    out += "},\"configuration\":";
    AppendJsonString(out, *choice.configuration);
  } else {
    out += "\"configuration\":null";
  }
  if (!choice.derived_from.empty()) {
    out += ",\"derived_from\":[";
    for (std::size_t i = 0; i < choice.derived_from.size(); ++i) {
      if (i > 0) out.push_back(',');
      out += "{\"configuration\":";
      AppendJsonString(out, choice.derived_from[i].first);
      out += ",\"weight\":";
      AppendJsonNumber(out, choice.derived_from[i].second);
      out.push_back('}');
    }
    out.push_back(']');
  }
  if (!choice.merge_type.empty()) {
    out += ",\"merge_type\":";
    AppendJsonString(out, choice.merge_type);
  }
  // Parameters nest by their dotted paths, each level in key order.
  out += ",\"parameters\":";
  AppendParameters(out, choice.parameters);
  out += ",\"topology\":";
  if (choice.topology.empty()) {
    out += "null";
  } else {
    AppendJsonString(out, choice.topology);
  }
  out.push_back('}');
}

}  // namespace

std::string EncodeAnswer(const Answer& answer, const Schema& schema) {
  // Keys in ascending order at every level.
  thread_local SortedKeysCache<StateFeature> state_keys;
  thread_local SortedKeysCache<PerformanceFeature> performance_keys;
  const SortedKeys& state = state_keys.Get(schema.state);
  const SortedKeys& performance = performance_keys.Get(schema.performance);
  thread_local BinCenterTexts centers;
  if (!answer.candidates.empty()) centers.Use(schema.state);
  std::string out;
  out.reserve(1024 + 640 * answer.candidates.size() + 96 * answer.rejected.size());

  out += "{\"candidates\":[";
  for (std::size_t i = 0; i < answer.candidates.size(); ++i) {
    if (i > 0) out.push_back(',');
    AppendCandidate(out, answer.candidates[i], state, centers);
  }
  out += "],\"choice\":";
  if (answer.choice) {
    AppendChoice(out, *answer.choice);
  } else {
    out += "null";
  }

  out += ",\"explain\":{\"state\":";
  AppendTerms(out, answer.explain_state, state);
  out += ",\"task\":";
  AppendTerms(out, answer.explain_task, performance);
  out.push_back('}');

  out += ",\"predicted\":{";
  {
    std::vector<const Prediction*> by_feature(schema.performance.size(), nullptr);
    for (const Prediction& p : answer.predicted) {
      if (p.feature < by_feature.size()) by_feature[p.feature] = &p;
    }
    bool first = true;
    for (std::size_t i : performance.order) {
      const Prediction* p = by_feature[i];
      if (p == nullptr) continue;
      if (!first) out.push_back(',');
      first = false;
      out += performance.Key(i);
      out += "{\"cycle_std\":";
      AppendJsonNumber(out, p->cycle_std);
      out += ",\"mean\":";
      AppendJsonNumber(out, p->mean);
      out += ",\"std\":";
      AppendJsonNumber(out, p->std);
      out += ",\"unit\":";
      AppendJsonString(out, p->unit);
      out.push_back('}');
    }
  }
  out.push_back('}');

  if (!answer.choice) {
    out += ",\"reason\":";
    AppendJsonString(out, answer.reason);
  }
  out += ",\"rejected\":[";
  for (std::size_t i = 0; i < answer.rejected.size(); ++i) {
    const Rejection& r = answer.rejected[i];
    if (i > 0) out.push_back(',');
    out += "{\"configuration\":";
    AppendJsonString(out, r.configuration);
    out += ",\"reason\":";
    AppendJsonString(out, r.reason);
    out += ",\"similarity\":";
    AppendJsonNumber(out, r.similarity);
    out.push_back('}');
  }
  out += "],\"similarity\":";
  AppendJsonNumber(out, answer.similarity);
  out.push_back('}');
  return out;
}

}  // namespace bblib
