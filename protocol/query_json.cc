#include "protocol/query_json.h"

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/experience.h"
#include "protocol/codec_tree.h"
#include "protocol/json_tree.h"
#include "protocol/query_json_scan.h"

namespace bblib {
namespace {

using protocol::Json;
using protocol::Pointer;

constexpr std::int64_t kMaxK = 10000;

Result<double> Weight(const Json& value, const std::string& field) {
  BBLIB_ASSIGN_OR_RETURN(double weight, protocol::AsNumber(value, field));
  if (weight < 0) return Unprocessable("weights must be >= 0", field);
  return weight;
}

// {feature: x | {"value": x, "weight": w}} for the state.
Status DecodeState(const Json& body, const Schema& schema, QueryRequest* out) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, "/state"));
  std::vector<bool> seen(schema.state.size(), false);
  for (auto it = body.begin(); it != body.end(); ++it) {
    std::string field = Pointer("/state", it.key());
    int index = schema.FindState(it.key());
    if (index < 0) return Unprocessable("unknown state feature '" + it.key() + "'", field);
    if (seen[static_cast<std::size_t>(index)]) {
      return Unprocessable("state feature '" + it.key() + "' is given twice", field);
    }
    seen[static_cast<std::size_t>(index)] = true;
    StateTerm term{static_cast<std::size_t>(index), 0, schema.state[index].weight};
    if (it->is_object()) {
      BBLIB_RETURN_IF_ERROR(protocol::CheckKeys(*it, field, {"value", "weight"}));
      BBLIB_ASSIGN_OR_RETURN(const Json* value, protocol::Member(*it, "value", field));
      BBLIB_ASSIGN_OR_RETURN(term.value, protocol::AsNumber(*value, field + "/value"));
      if (const Json* weight = protocol::OptionalMember(*it, "weight")) {
        BBLIB_ASSIGN_OR_RETURN(term.weight, Weight(*weight, field + "/weight"));
      }
    } else {
      BBLIB_ASSIGN_OR_RETURN(term.value, protocol::AsNumber(*it, field));
    }
    out->state.push_back(term);
  }
  return Status::Ok();
}

// {feature: x | {"value"?: x, "weight"?: w}} for the task.
Status DecodeTask(const Json& body, const Schema& schema, QueryRequest* out) {
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, "/task"));
  std::vector<bool> seen(schema.performance.size(), false);
  for (auto it = body.begin(); it != body.end(); ++it) {
    std::string field = Pointer("/task", it.key());
    int index = schema.FindPerformance(it.key());
    if (index < 0) return Unprocessable("unknown performance feature '" + it.key() + "'", field);
    if (seen[static_cast<std::size_t>(index)]) {
      return Unprocessable("task feature '" + it.key() + "' is given twice", field);
    }
    seen[static_cast<std::size_t>(index)] = true;
    const PerformanceFeature& feature = schema.performance[index];
    TaskTerm term{static_cast<std::size_t>(index), std::nullopt, 1.0};
    if (it->is_object()) {
      BBLIB_RETURN_IF_ERROR(protocol::CheckKeys(*it, field, {"value", "weight"}));
      if (const Json* value = protocol::OptionalMember(*it, "value")) {
        BBLIB_ASSIGN_OR_RETURN(double v, protocol::AsNumber(*value, field + "/value"));
        term.value = v;
      }
      if (const Json* weight = protocol::OptionalMember(*it, "weight")) {
        BBLIB_ASSIGN_OR_RETURN(term.weight, Weight(*weight, field + "/weight"));
      }
    } else {
      BBLIB_ASSIGN_OR_RETURN(double v, protocol::AsNumber(*it, field));
      term.value = v;
    }
    if (!term.value && feature.kind == PerformanceKind::kAction) {
      return Unprocessable("action feature '" + feature.name + "' needs a value", field + "/value");
    }
    out->task.push_back(term);
  }
  return Status::Ok();
}

Result<double> Fraction(const Json& value, const std::string& field) {
  BBLIB_ASSIGN_OR_RETURN(double x, protocol::AsNumber(value, field));
  if (x < 0 || x > 1) return Unprocessable("must lie in [0, 1]", field);
  return x;
}

Status DecodeOptions(const Json& body, QueryRequest* q) {
  if (const Json* setups = protocol::OptionalMember(body, "setups")) {
    BBLIB_RETURN_IF_ERROR(protocol::ExpectArray(*setups, "/setups", 1000));
    if (setups->empty()) return Unprocessable("setups must not be empty (leave it out: all)", "/setups");
    for (std::size_t i = 0; i < setups->size(); ++i) {
      std::string field = Pointer("/setups", i);
      BBLIB_ASSIGN_OR_RETURN(std::string setup, protocol::AsString((*setups)[i], field));
      BBLIB_RETURN_IF_ERROR(ValidateSetup(setup, field));
      q->setups.push_back(setup);
    }
  }
  if (const Json* v = protocol::OptionalMember(body, "prefer_real")) {
    BBLIB_ASSIGN_OR_RETURN(q->prefer_real, protocol::AsBool(*v, "/prefer_real"));
  }
  if (const Json* v = protocol::OptionalMember(body, "criticize")) {
    BBLIB_ASSIGN_OR_RETURN(q->criticize, protocol::AsBool(*v, "/criticize"));
  }
  if (const Json* v = protocol::OptionalMember(body, "k")) {
    BBLIB_ASSIGN_OR_RETURN(std::int64_t k, protocol::AsInteger(*v, "/k", std::numeric_limits<std::int64_t>::min(),
                                                               std::numeric_limits<std::int64_t>::max()));
    if (k < 1 || k > kMaxK) return Unprocessable("k must lie in [1, 10000]", "/k");
    q->k = static_cast<int>(k);
  }
  if (const Json* v = protocol::OptionalMember(body, "min_relative_similarity")) {
    BBLIB_ASSIGN_OR_RETURN(q->min_relative_similarity, Fraction(*v, "/min_relative_similarity"));
  }
  if (const Json* v = protocol::OptionalMember(body, "max_failure_rate")) {
    BBLIB_ASSIGN_OR_RETURN(q->max_failure_rate, Fraction(*v, "/max_failure_rate"));
  }
  if (const Json* v = protocol::OptionalMember(body, "missing")) {
    BBLIB_ASSIGN_OR_RETURN(std::string missing, protocol::AsString(*v, "/missing"));
    if (missing == "safe") {
      q->missing = MissingPolicy::kSafe;
    } else if (missing == "curious") {
      q->missing = MissingPolicy::kCurious;
    } else {
      return Unprocessable("missing is 'safe' or 'curious'", "/missing");
    }
  }
  if (const Json* v = protocol::OptionalMember(body, "ballpark")) {
    BBLIB_ASSIGN_OR_RETURN(std::string method, protocol::AsString(*v, "/ballpark"));
    bool known = false;
    for (auto m : {BallparkMethod::kBest, BallparkMethod::kRandom, BallparkMethod::kWeighted,
                   BallparkMethod::kAverage}) {
      if (method == BallparkMethodName(m)) {
        q->ballpark = m;
        known = true;
      }
    }
    if (!known) return Unprocessable("ballpark is best, random, weighted or average", "/ballpark");
  }
  if (const Json* v = protocol::OptionalMember(body, "seed")) {
    BBLIB_ASSIGN_OR_RETURN(std::int64_t seed, protocol::AsInteger(*v, "/seed", 0,
                                                                  std::numeric_limits<std::int64_t>::max()));
    q->seed = static_cast<std::uint64_t>(seed);
  }
  return Status::Ok();
}

}  // namespace

// The reference decoder (protocol/query_json_scan.h): every error body comes from here.
Result<QueryRequest> protocol::DecodeQueryTree(std::string_view json, const Schema& schema) {
  BBLIB_ASSIGN_OR_RETURN(Json body, protocol::ParseJson(json));
  BBLIB_RETURN_IF_ERROR(protocol::ExpectObject(body, ""));
  BBLIB_RETURN_IF_ERROR(protocol::CheckKeys(
      body, "", {"state", "task", "setups", "prefer_real", "k", "min_relative_similarity",
                 "missing", "criticize", "max_failure_rate", "ballpark", "seed"}));
  QueryRequest q;
  if (const Json* state = protocol::OptionalMember(body, "state")) {
    BBLIB_RETURN_IF_ERROR(DecodeState(*state, schema, &q));
  }
  if (const Json* task = protocol::OptionalMember(body, "task")) {
    BBLIB_RETURN_IF_ERROR(DecodeTask(*task, schema, &q));
  }
  BBLIB_RETURN_IF_ERROR(DecodeOptions(body, &q));
  return q;
}

Result<QueryRequest> DecodeQuery(std::string_view json, const Schema& schema) {
  // The one-pass scanner accepts what the tree decoder accepts, with the same result; it gives
  // up on every error (and on rarer forms), and the tree decoder then answers.
  if (std::optional<QueryRequest> scanned = protocol::ScanQuery(json, schema)) {
    return std::move(*scanned);
  }
  return protocol::DecodeQueryTree(json, schema);
}

std::string EncodeQuery(const QueryRequest& q, const Schema& schema) {
  Json out = Json::object();
  Json state = Json::object();
  for (const StateTerm& t : q.state) {
    state[schema.state.at(t.feature).name] = {{"value", t.value}, {"weight", t.weight}};
  }
  Json task = Json::object();
  for (const TaskTerm& t : q.task) {
    Json term = {{"weight", t.weight}};
    if (t.value) term["value"] = *t.value;
    task[schema.performance.at(t.feature).name] = term;
  }
  out["state"] = state;
  out["task"] = task;
  if (!q.setups.empty()) out["setups"] = q.setups;
  out["prefer_real"] = q.prefer_real;
  out["k"] = q.k;
  out["min_relative_similarity"] = q.min_relative_similarity;
  out["missing"] = MissingPolicyName(q.missing);
  out["criticize"] = q.criticize;
  out["max_failure_rate"] = q.max_failure_rate;
  out["ballpark"] = BallparkMethodName(q.ballpark);
  out["seed"] = q.seed;
  return protocol::DumpJson(out);
}

}  // namespace bblib
