// The JSON of the query (POST /v1/casebases/{cb}/query, SPEC sections 4 and 5) and of its
// answer.
//
//   Result<QueryRequest> request = DecodeQuery(body, schema);   // then query::Retrieve
//   std::string json = EncodeAnswer(answer, schema);             // deterministic, byte for byte
//
// Query body: {"state": {feature: x | {"value": x, "weight": w}}, "task": {feature: x |
// {"value"?: x, "weight"?: w}}, "setups": [..], "prefer_real", "k", "min_relative_similarity",
// "missing": "safe"|"curious", "criticize", "max_failure_rate", "ballpark":
// "best"|"random"|"weighted"|"average", "seed"}; every field optional with SPEC section 4's
// default. Feature names match after normalization and through aliases.
// Decoding is strict (protocol/json_tree.h: nesting capped while parsing, no duplicate keys,
// finite numbers, integers range-checked): malformed JSON, wrong types, non-finite numbers,
// unknown fields and missing members are kInvalidArgument (400); unknown feature names, a
// feature given twice (through an alias), negative weights, an action task feature without a
// value and out-of-range options are kUnprocessable (422); details "field" is the JSON pointer.
// Answer: {"choice": {...} | null, "similarity", "predicted": {feature: {"mean", "std",
// "cycle_std", "unit"}}, "candidates": [{"configuration", "similarity", "state_similarity",
// "task_similarity", "evaluation": {"setup", "n", "failures", "context": {feature: center}}}],
// "rejected": [{"configuration", "similarity", "reason"}], "explain": {"state": {feature:
// {"weight", "squared_error", "contribution"}}, "task": {...}}, and "reason" without choice}.
// Keys are sorted and numbers shortest round-trip, so equal answers encode to equal bytes.
// Thread-safe (pure functions); no exception leaves them.
#pragma once

#include <string>
#include <string_view>

#include "core/query_request.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib {

Result<QueryRequest> DecodeQuery(std::string_view json, const Schema& schema);
// Every field written out (weights and defaults explicit); DecodeQuery reads it back equal.
std::string EncodeQuery(const QueryRequest& request, const Schema& schema);

std::string EncodeAnswer(const Answer& answer, const Schema& schema);
// For clients: reads an answer of this schema back (EncodeAnswer of the result gives the same
// bytes).
Result<Answer> DecodeAnswer(std::string_view json, const Schema& schema);

}  // namespace bblib
