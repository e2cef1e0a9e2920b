// EncodeAnswer (protocol/query_answer_writer.cc) against the JsonWriter encoder it replaced,
// kept here verbatim as the reference: on the bench's answer shape and on random answers (every
// optional part present or not, features missing, repeated or out of range, names that need
// escaping or are not valid UTF-8, numbers of every magnitude) the bytes are equal. A choice's
// parameters (written without the tree since session 6) are also tested alone, on nested,
// colliding and oddly sorting dotted paths and on doubles whose nlohmann (Grisu2) digits are
// not the shortest ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/context.h"
#include "protocol/codec_tree.h"
#include "protocol/json_tree.h"
#include "protocol/json_writer.h"
#include "protocol/query_json.h"

namespace bblib {
namespace {

// The reference: EncodeAnswer of protocol/query_json.cc as it was before session 5 (on
// protocol::JsonWriter), verbatim but for its name.

// Indices of `features` in ascending order of their names (a JSON object's key order).
template <typename Feature>
std::vector<std::size_t> ByName(const std::vector<Feature>& features) {
  std::vector<std::size_t> order(features.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return features[a].name < features[b].name;
  });
  return order;
}

template <typename Feature>
void WriteTerms(protocol::JsonWriter& w, const std::vector<ExplainTerm>& terms,
                const std::vector<std::size_t>& order, const std::vector<Feature>& features) {
  // Keyed by feature name: the terms in name order (a feature appears at most once).
  std::vector<const ExplainTerm*> by_feature(order.size(), nullptr);
  for (const ExplainTerm& t : terms) {
    if (t.feature < by_feature.size()) by_feature[t.feature] = &t;
  }
  w.BeginObject();
  for (std::size_t i : order) {
    const ExplainTerm* t = by_feature[i];
    if (t == nullptr) continue;
    w.Key(features[i].name).BeginObject();
    w.Key("contribution").Value(t->contribution);
    w.Key("squared_error").Value(t->squared_error);
    w.Key("weight").Value(t->weight);
    w.EndObject();
  }
  w.EndObject();
}

std::string ReferenceEncodeAnswer(const Answer& answer, const Schema& schema) {
  // Written directly (no JSON tree: this runs once per query), keys in ascending order.
  const std::vector<std::size_t> state_order = ByName(schema.state);
  const std::vector<std::size_t> performance_order = ByName(schema.performance);
  protocol::JsonWriter w;
  w.BeginObject();

  w.Key("candidates").BeginArray();
  for (const Candidate& c : answer.candidates) {
    w.BeginObject();
    w.Key("configuration").String(c.configuration);
    w.Key("evaluation").BeginObject();
    w.Key("context").BeginObject();
    const Context context{c.evaluation.context};
    for (std::size_t i : state_order) {
      if (context.Has(i)) w.Key(schema.state[i].name).Value(context.Value(schema, i));
    }
    w.EndObject();
    w.Key("failures").Int(c.evaluation.failures);
    w.Key("n").Int(c.evaluation.n);
    w.Key("setup").String(c.evaluation.setup);
    w.EndObject();
    w.Key("similarity").Value(c.similarity);
    w.Key("state_similarity").Value(c.state_similarity);
    w.Key("task_similarity").Value(c.task_similarity);
    w.EndObject();
  }
  w.EndArray();

  w.Key("choice");
  if (!answer.choice) {
    w.Null();
  } else {
    const Choice& choice = *answer.choice;
    w.BeginObject();
    if (choice.configuration) {
      std::vector<std::pair<std::string, double>> behaviors(choice.behaviors);
      std::stable_sort(behaviors.begin(), behaviors.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      w.Key("behaviors").BeginObject();
      for (std::size_t i = 0; i < behaviors.size(); ++i) {
        // A repeated name keeps its last weight, as an object assignment would.
        if (i + 1 < behaviors.size() && behaviors[i + 1].first == behaviors[i].first) continue;
        w.Key(behaviors[i].first).Value(behaviors[i].second);
      }
      w.EndObject();
      w.Key("configuration").String(*choice.configuration);
    } else {
      w.Key("configuration").Null();
    }
    if (!choice.derived_from.empty()) {
      w.Key("derived_from").BeginArray();
      for (const auto& [name, weight] : choice.derived_from) {
        w.BeginObject().Key("configuration").String(name).Key("weight").Value(weight).EndObject();
      }
      w.EndArray();
    }
    if (!choice.merge_type.empty()) w.Key("merge_type").String(choice.merge_type);
    // Parameters nest by their dotted paths; the tree encoder orders each level.
    w.Key("parameters").Raw(protocol::DumpJson(protocol::EncodeParameters(choice.parameters)));
    w.Key("topology");
    if (choice.topology.empty()) {
      w.Null();
    } else {
      w.String(choice.topology);
    }
    w.EndObject();
  }

  w.Key("explain").BeginObject();
  w.Key("state");
  WriteTerms(w, answer.explain_state, state_order, schema.state);
  w.Key("task");
  WriteTerms(w, answer.explain_task, performance_order, schema.performance);
  w.EndObject();

  w.Key("predicted").BeginObject();
  {
    std::vector<const Prediction*> by_feature(schema.performance.size(), nullptr);
    for (const Prediction& p : answer.predicted) {
      if (p.feature < by_feature.size()) by_feature[p.feature] = &p;
    }
    for (std::size_t i : performance_order) {
      const Prediction* p = by_feature[i];
      if (p == nullptr) continue;
      w.Key(schema.performance[i].name).BeginObject();
      w.Key("cycle_std").Value(p->cycle_std);
      w.Key("mean").Value(p->mean);
      w.Key("std").Value(p->std);
      w.Key("unit").String(p->unit);
      w.EndObject();
    }
  }
  w.EndObject();

  if (!answer.choice) w.Key("reason").String(answer.reason);
  w.Key("rejected").BeginArray();
  for (const Rejection& r : answer.rejected) {
    w.BeginObject();
    w.Key("configuration").String(r.configuration);
    w.Key("reason").String(r.reason);
    w.Key("similarity").Value(r.similarity);
    w.EndObject();
  }
  w.EndArray();
  w.Key("similarity").Value(answer.similarity);
  w.EndObject();
  return w.Take();
}


// Random answers over `schema`.
class AnswerGenerator {
 public:
  AnswerGenerator(std::uint32_t seed, const Schema& schema) : rng_(seed), schema_(schema) {}

  Answer Make() {
    Answer a;
    const int candidates = Int(0, 6);
    for (int i = 0; i < candidates; ++i) {
      Candidate c;
      c.configuration = Name();
      c.similarity = Number();
      c.state_similarity = Number();
      c.task_similarity = Number();
      // Bins: a short, full or long vector, -1 where missing.
      const std::size_t size = schema_.state.size() + static_cast<std::size_t>(Int(0, 2)) -
                               static_cast<std::size_t>(Int(0, 2));
      for (std::size_t f = 0; f < size; ++f) c.evaluation.context.push_back(Int(-1, 30));
      c.evaluation.setup = Pick({"sim", "real", "sim:ode-v1"});
      c.evaluation.n = Int(0, 1000);
      c.evaluation.failures = Chance(10) ? std::numeric_limits<std::int64_t>::max() : Int(0, 9);
      a.candidates.push_back(c);
    }
    if (Chance(80)) {
      Choice choice;
      if (Chance(80)) choice.configuration = Name();
      const int behaviors = Int(0, 4);
      for (int i = 0; i < behaviors; ++i) {
        choice.behaviors.emplace_back(Pick({"walk", "trot", "walk", "b\"x", "z"}), Number());
      }
      if (Chance(40)) {
        const int n = Int(1, 3);
        for (int i = 0; i < n; ++i) choice.derived_from.emplace_back(Name(), Number());
      }
      if (Chance(60)) choice.merge_type = Pick({"wta", "weighted", "m\u00e9"});
      const int parameters = Int(0, 5);
      for (int i = 0; i < parameters; ++i) {
        choice.parameters[Pick({"walking_speed.SpeedX", "walking_speed.LiftTime", "posture.a.b",
                                "flat", "x.y"})] = Number();
      }
      if (Chance(50)) choice.topology = Pick({"tripod", "wave", "t\n"});
      a.choice = choice;
    } else {
      a.reason = Pick({"", "no candidate", "every candidate fails: \"x\"", "\xff\xfe bad"});
    }
    a.similarity = Number();
    const int predicted = Int(0, static_cast<int>(schema_.performance.size()) + 2);
    for (int i = 0; i < predicted; ++i) {
      Prediction p;
      p.feature = static_cast<std::size_t>(Int(0, static_cast<int>(schema_.performance.size())));
      p.mean = Number();
      p.std = Number();
      p.cycle_std = Number();
      p.unit = Pick({"mm/s", "W", "deg/s", "\u00b0"});
      a.predicted.push_back(p);
    }
    for (auto* terms : {&a.explain_state, &a.explain_task}) {
      const std::size_t features =
          terms == &a.explain_state ? schema_.state.size() : schema_.performance.size();
      const int n = Int(0, static_cast<int>(features) + 2);
      for (int i = 0; i < n; ++i) {
        ExplainTerm t;
        t.feature = static_cast<std::size_t>(Int(0, static_cast<int>(features)));
        t.weight = Number();
        t.squared_error = Number();
        t.contribution = Number();
        terms->push_back(t);
      }
    }
    const int rejected = Int(0, 3);
    for (int i = 0; i < rejected; ++i) {
      a.rejected.push_back({Name(), Number(), Pick({"failure rate 0.40 > 0.20", "tab\there"})});
    }
    return a;
  }

 private:
  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool Chance(int percent) { return Int(0, 99) < percent; }
  std::string Pick(std::initializer_list<const char*> options) {
    std::vector<const char*> v(options);
    return v[static_cast<std::size_t>(Int(0, static_cast<int>(v.size()) - 1))];
  }
  std::string Name() {
    if (Chance(10)) return Pick({"quote\"d", "back\\slash", "ctl\x01", "\xc3\xa9t\xc3\xa9", "\xc3"});
    return "config_" + std::to_string(Int(0, 99));
  }
  double Number() {
    switch (Int(0, 9)) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return static_cast<double>(Int(-100, 100));
      case 3: return std::ldexp(std::uniform_real_distribution<double>(0.5, 1)(rng_), Int(-80, 80));
      case 4: return Chance(50) ? std::numeric_limits<double>::infinity()
                                : std::numeric_limits<double>::quiet_NaN();
      case 5: return 1e15 * Int(1, 20);
      case 6: return 1e-5 * Int(1, 20);
      default: return std::uniform_real_distribution<double>(0, 1)(rng_);
    }
  }

  std::mt19937 rng_;
  const Schema& schema_;
};

TEST(AnswerWriterTest, EqualsTheJsonWriterEncoderOnRandomAnswers) {
  const Schema schema = ReferenceHexapodSchema();
  AnswerGenerator generator(4242, schema);
  int with_choice = 0;
  for (int i = 0; i < 5000; ++i) {
    const Answer answer = generator.Make();
    const std::string reference = ReferenceEncodeAnswer(answer, schema);
    ASSERT_EQ(EncodeAnswer(answer, schema), reference) << "answer " << i;
    if (answer.choice) ++with_choice;
  }
  EXPECT_GT(with_choice, 1000);
}

TEST(AnswerWriterTest, EqualsTheJsonWriterEncoderOnAnEmptyAnswerAndAnotherSchema) {
  Schema schema = ReferenceHexapodSchema();
  EXPECT_EQ(EncodeAnswer(Answer{}, schema), ReferenceEncodeAnswer(Answer{}, schema));
  // Feature names that sort differently from their schema order and need escaping.
  schema.state[0].name = "z\"quoted";
  schema.state[1].name = "A";
  schema.performance[0].name = "\xc3\xa9";
  AnswerGenerator generator(99, schema);
  for (int i = 0; i < 500; ++i) {
    const Answer answer = generator.Make();
    ASSERT_EQ(EncodeAnswer(answer, schema), ReferenceEncodeAnswer(answer, schema)) << i;
  }
}

// EncodeAnswer keeps per thread what it made for the last schema (sorted keys, bin center
// texts): schemas that alternate, with the same names but other bins, or other names, must each
// be written as the reference writes them.
TEST(AnswerWriterTest, AlternatingSchemasAreEachWrittenAsTheReferenceWritesThem) {
  std::vector<Schema> schemas(4, ReferenceHexapodSchema());
  schemas[1].state[0].step /= 2;  // the same names, other centers
  schemas[1].state[2].min -= 5;
  schemas[2].state[3].name = "a_first";  // another order
  schemas[2].performance[1].name = "zz";
  schemas[3].state.pop_back();  // fewer features
  schemas[3].performance.pop_back();
  std::vector<AnswerGenerator> generators;
  for (std::size_t k = 0; k < schemas.size(); ++k) {
    generators.emplace_back(static_cast<std::uint32_t>(500 + k), schemas[k]);
  }
  for (int i = 0; i < 2000; ++i) {
    const std::size_t k = static_cast<std::size_t>(i * 7 + i / 5) % schemas.size();
    const Answer answer = generators[k].Make();
    ASSERT_EQ(EncodeAnswer(answer, schemas[k]), ReferenceEncodeAnswer(answer, schemas[k]))
        << "answer " << i << " of schema " << k;
  }
}

// The parameters as the reference writes them (the tree encoder), taken out of the answer.
std::string EncodedParameters(const std::map<std::string, double>& parameters, bool reference) {
  Answer answer;
  answer.choice = Choice{};
  answer.choice->parameters = parameters;
  const Schema schema = ReferenceHexapodSchema();
  const std::string text =
      reference ? ReferenceEncodeAnswer(answer, schema) : EncodeAnswer(answer, schema);
  const std::size_t start = text.find("\"parameters\":");
  const std::size_t end = text.find(",\"topology\":");
  if (start == std::string::npos || end == std::string::npos) return "missing: " + text;
  return text.substr(start, end - start);
}

TEST(AnswerWriterTest, ParametersEqualTheTreeEncoderOnNestedAndCollidingPaths) {
  const std::vector<std::map<std::string, double>> cases = {
      {},
      {{"flat", 1.0}},
      {{"a", 1.0}, {"a.b", 2.0}},               // a value and a group: the value stays
      {{"a", 1.0}, {"a.b.c", 2.0}, {"b", 3.0}},  // deeper below a value
      {{"a.b", 1.0}, {"a.b.c", 2.0}, {"a.c", 3.0}},
      {{"a-x", 1.0}, {"a.b", 2.0}},              // '-' < '.': "a-x" first flat, "a" first nested
      {{"a.b", 1.0}, {"a0", 2.0}, {"a/", 3.0}},
      {{"", 1.0}},
      {{".", 1.0}},
      {{"a.", 1.0}, {"a..b", 2.0}},
      {{".a", 1.0}, {"", 2.0}},
      {{"x.y.z.w", 0.1}, {"x.y.a", 0.2}, {"x.b", -0.0}, {"x.y.z.v", 1e300}},
      {{"n", std::numeric_limits<double>::quiet_NaN()},
       {"i", std::numeric_limits<double>::infinity()}},
      {{"q\"uote", 1.0}, {"a.b", 2.0}},   // needs escaping: the tree encoder writes it
      {{"back\\slash.x", 1.0}},
      {{"ctl\x01", 1.0}},
      {{"\xc3\xa9t\xc3\xa9.b", 1.0}, {"a", 2.0}},
      {{"\xc3", 1.0}},                    // not valid UTF-8
      {{"del\x7f", 1.0}},
  };
  for (const auto& parameters : cases) {
    std::string label;
    for (const auto& [path, value] : parameters) label += "[" + path + "]";
    EXPECT_EQ(EncodedParameters(parameters, false), EncodedParameters(parameters, true)) << label;
  }
}

TEST(AnswerWriterTest, ParametersEqualTheTreeEncoderOnRandomPathsAndDoubles) {
  std::mt19937 rng(2027);
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const std::vector<std::string> segments = {"a", "b", "a-x", "a0", "", "A", "z", "_", "ab",
                                             "walking_speed", "SpeedX", "x y", "~"};
  int shortest_differs = 0;  // numbers where AppendJsonNumber's digits are not nlohmann's
  for (int round = 0; round < 4000; ++round) {
    std::map<std::string, double> parameters;
    const int count = pick(7);
    for (int i = 0; i < count; ++i) {
      std::string path = segments[static_cast<std::size_t>(pick(static_cast<int>(segments.size())))];
      const int depth = pick(4);
      for (int d = 0; d < depth; ++d) {
        path += "." + segments[static_cast<std::size_t>(pick(static_cast<int>(segments.size())))];
      }
      if (pick(50) == 0) path += "\"";
      double value = 0;
      switch (pick(4)) {
        case 0: value = std::uniform_real_distribution<double>(-10, 10)(rng); break;
        case 1: value = static_cast<double>(pick(2000) - 1000) / 8.0; break;
        case 2: {  // any finite double, from its bits
          std::uint64_t bits = (static_cast<std::uint64_t>(rng()) << 32) | rng();
          value = std::bit_cast<double>(bits);
          if (!std::isfinite(value)) value = 1.5;
          break;
        }
        default: value = std::ldexp(std::uniform_real_distribution<double>(0.5, 1)(rng), pick(120) - 60);
      }
      std::string shortest;
      protocol::AppendJsonNumber(shortest, value);
      if (shortest != protocol::DumpJson(protocol::Json(value))) ++shortest_differs;
      parameters[path] = value;
    }
    ASSERT_EQ(EncodedParameters(parameters, false), EncodedParameters(parameters, true))
        << "round " << round;
  }
  // The digits matter: some of these doubles print differently in the two notations.
  EXPECT_GT(shortest_differs, 0);
}

}  // namespace
}  // namespace bblib
