// DecodeAnswer (protocol/query_json.h): reads EncodeAnswer's form back, for clients.
#include <algorithm>
#include <limits>

#include "protocol/codec_tree.h"
#include "protocol/json_tree.h"
#include "protocol/query_json.h"

namespace bblib {
namespace {

using protocol::Json;
using protocol::Pointer;

constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();

Result<std::size_t> PerformanceIndex(const Schema& schema, const std::string& name,
                                     const std::string& field) {
  int index = schema.FindPerformance(name);
  if (index < 0) return Unprocessable("unknown performance feature '" + name + "'", field);
  return static_cast<std::size_t>(index);
}

Result<std::vector<int>> DecodeContextBins(const Json& body, const Schema& schema,
                                           const std::string& field) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, field));
  std::vector<int> bins(schema.state.size(), Context::kMissing);
  for (auto it = body.begin(); it != body.end(); ++it) {
    int index = schema.FindState(it.key());
    if (index < 0) return Unprocessable("unknown state feature '" + it.key() + "'", Pointer(field, it.key()));
    BBLIB_ASSIGN_OR_RETURN(double value, protocol::AsNumber(*it, Pointer(field, it.key())));
    bins[static_cast<std::size_t>(index)] = schema.state[index].Bin(value);
  }
  return bins;
}

Status DecodeTerms(const Json& body, bool state, const Schema& schema, const std::string& field,
                   std::vector<ExplainTerm>* out) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, field));
  for (auto it = body.begin(); it != body.end(); ++it) {
    std::string at = Pointer(field, it.key());
    int index = state ? schema.FindState(it.key()) : schema.FindPerformance(it.key());
    if (index < 0) return Unprocessable("unknown feature '" + it.key() + "'", at);
    ExplainTerm term;
    term.feature = static_cast<std::size_t>(index);
    BBLIB_ASSIGN_OR_RETURN(term.weight, protocol::GetNumber(*it, "weight", at));
    BBLIB_ASSIGN_OR_RETURN(term.squared_error, protocol::GetNumber(*it, "squared_error", at));
    BBLIB_ASSIGN_OR_RETURN(term.contribution, protocol::GetNumber(*it, "contribution", at));
    out->push_back(term);
  }
  return Status::Ok();
}

Result<Choice> DecodeChoice(const Json& body) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, "/choice"));
  Choice choice;
  if (const Json* name = protocol::OptionalMember(body, "configuration")) {
    BBLIB_ASSIGN_OR_RETURN(std::string value, protocol::AsString(*name, "/choice/configuration"));
    choice.configuration = value;
  }
  BBLIB_RETURN_IF_ERROR(protocol::GetOptionalString(body, "topology", "/choice", &choice.topology));
  BBLIB_RETURN_IF_ERROR(protocol::GetOptionalString(body, "merge_type", "/choice", &choice.merge_type));
  if (const Json* behaviors = protocol::OptionalMember(body, "behaviors")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*behaviors, "/choice/behaviors"));
    for (auto it = behaviors->begin(); it != behaviors->end(); ++it) {
      BBLIB_ASSIGN_OR_RETURN(double w, protocol::AsNumber(*it, Pointer("/choice/behaviors", it.key())));
      choice.behaviors.emplace_back(it.key(), w);
    }
  }
  if (const Json* parameters = protocol::OptionalMember(body, "parameters")) {
    BBLIB_RETURN_IF_ERROR(protocol::DecodeParameters(*parameters, "/choice/parameters", &choice.parameters));
  }
  if (const Json* derived = protocol::OptionalMember(body, "derived_from")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*derived, "/choice/derived_from", 100000));
    for (std::size_t i = 0; i < derived->size(); ++i) {
      std::string at = Pointer("/choice/derived_from", i);
      BBLIB_ASSIGN_OR_RETURN(std::string name, protocol::GetString((*derived)[i], "configuration", at));
      BBLIB_ASSIGN_OR_RETURN(double w, protocol::GetNumber((*derived)[i], "weight", at));
      choice.derived_from.emplace_back(name, w);
    }
  }
  return choice;
}

}  // namespace

Result<Answer> DecodeAnswer(std::string_view json, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, protocol::ParseJson(json));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, ""));
  Answer answer;
  if (const Json* choice = protocol::OptionalMember(body, "choice")) {
    BBLIB_ASSIGN_OR_RETURN(Choice decoded, DecodeChoice(*choice));
    answer.choice = std::move(decoded);
  }
  BBLIB_ASSIGN_OR_RETURN(answer.similarity, protocol::GetNumber(body, "similarity", ""));
  BBLIB_RETURN_IF_ERROR(protocol::GetOptionalString(body, "reason", "", &answer.reason));
  if (const Json* predicted = protocol::OptionalMember(body, "predicted")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*predicted, "/predicted"));
    for (auto it = predicted->begin(); it != predicted->end(); ++it) {
      std::string at = Pointer("/predicted", it.key());
      Prediction p;
      BBLIB_ASSIGN_OR_RETURN(p.feature, PerformanceIndex(schema, it.key(), at));
      BBLIB_ASSIGN_OR_RETURN(p.mean, protocol::GetNumber(*it, "mean", at));
      BBLIB_ASSIGN_OR_RETURN(p.std, protocol::GetNumber(*it, "std", at));
      BBLIB_ASSIGN_OR_RETURN(p.cycle_std, protocol::GetNumber(*it, "cycle_std", at));
      BBLIB_ASSIGN_OR_RETURN(p.unit, protocol::GetString(*it, "unit", at));
      answer.predicted.push_back(p);
    }
    std::sort(answer.predicted.begin(), answer.predicted.end(),
              [](const Prediction& a, const Prediction& b) { return a.feature < b.feature; });
  }
  if (const Json* candidates = protocol::OptionalMember(body, "candidates")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*candidates, "/candidates", 100000));
    for (std::size_t i = 0; i < candidates->size(); ++i) {
      const Json& c = (*candidates)[i];
      std::string at = Pointer("/candidates", i);
      Candidate candidate;
      BBLIB_ASSIGN_OR_RETURN(candidate.configuration, protocol::GetString(c, "configuration", at));
      BBLIB_ASSIGN_OR_RETURN(candidate.similarity, protocol::GetNumber(c, "similarity", at));
      BBLIB_ASSIGN_OR_RETURN(candidate.state_similarity, protocol::GetNumber(c, "state_similarity", at));
      BBLIB_ASSIGN_OR_RETURN(candidate.task_similarity, protocol::GetNumber(c, "task_similarity", at));
      BBLIB_ASSIGN_OR_RETURN(const Json* e, protocol::Member(c, "evaluation", at));
      std::string eat = at + "/evaluation";
      BBLIB_ASSIGN_OR_RETURN(candidate.evaluation.setup, protocol::GetString(*e, "setup", eat));
      BBLIB_ASSIGN_OR_RETURN(const Json* n, protocol::Member(*e, "n", eat));
      BBLIB_ASSIGN_OR_RETURN(candidate.evaluation.n, protocol::AsInteger(*n, eat + "/n", 0, kMaxCount));
      BBLIB_ASSIGN_OR_RETURN(const Json* f, protocol::Member(*e, "failures", eat));
      BBLIB_ASSIGN_OR_RETURN(candidate.evaluation.failures,
                             protocol::AsInteger(*f, eat + "/failures", 0, kMaxCount));
      BBLIB_ASSIGN_OR_RETURN(const Json* context, protocol::Member(*e, "context", eat));
      BBLIB_ASSIGN_OR_RETURN(candidate.evaluation.context,
                             DecodeContextBins(*context, schema, eat + "/context"));
      answer.candidates.push_back(candidate);
    }
  }
  if (const Json* rejected = protocol::OptionalMember(body, "rejected")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*rejected, "/rejected", 100000));
    for (std::size_t i = 0; i < rejected->size(); ++i) {
      std::string at = Pointer("/rejected", i);
      Rejection r;
      BBLIB_ASSIGN_OR_RETURN(r.configuration, protocol::GetString((*rejected)[i], "configuration", at));
      BBLIB_ASSIGN_OR_RETURN(r.similarity, protocol::GetNumber((*rejected)[i], "similarity", at));
      BBLIB_ASSIGN_OR_RETURN(r.reason, protocol::GetString((*rejected)[i], "reason", at));
      answer.rejected.push_back(r);
    }
  }
  if (const Json* explain = protocol::OptionalMember(body, "explain")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(*explain, "/explain"));
    if (const Json* s = protocol::OptionalMember(*explain, "state")) {
      BBLIB_RETURN_IF_ERROR(DecodeTerms(*s, true, schema, "/explain/state", &answer.explain_state));
    }
    if (const Json* t = protocol::OptionalMember(*explain, "task")) {
      BBLIB_RETURN_IF_ERROR(DecodeTerms(*t, false, schema, "/explain/task", &answer.explain_task));
    }
  }
  return answer;
}

}  // namespace bblib
