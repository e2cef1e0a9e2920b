// Internal to protocol/: the two decoders behind DecodeQuery (protocol/query_json.h).
//
//   ScanQuery       reads a query body in one pass over the text, with no JSON tree and no
//                   per-value allocation, and accepts it only when the tree decoder would accept
//                   it with the same QueryRequest (bit for bit). It gives up (std::nullopt) on
//                   any error and on the forms it does not read: string escapes, bytes >= 0x80,
//                   a byte-order mark, integers outside 64 bits, numbers that underflow or
//                   overflow, anything after the closing brace (nlohmann ends at a NUL byte).
//   DecodeQueryTree the reference: nlohmann's DOM with json_tree.h's strict parse (depth cap,
//                   duplicate keys) and typed accessors. It gives every error body.
//
// DecodeQuery = ScanQuery, else DecodeQueryTree: an accepted query costs one scan, a refused one
// a scan plus the tree decode, and every error body is the tree decoder's. The scanner follows
// the tree decoder's rules (protocol/query_json.cc): object members in ascending byte order of
// their keys (state and task terms come out in that order), null members of the body and of a
// term's "weight" (and a task term's "value") read as absent, integers as nlohmann classifies
// them ("-0" is the integer 0, a float with an integral value is an integer for k and seed).
// tests/protocol/query_scan_test.cc and the fuzz target fuzz_query_json check the two against
// each other. Thread-safe (pure functions).
#pragma once

#include <optional>
#include <string_view>

#include "core/query_request.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib::protocol {

std::optional<QueryRequest> ScanQuery(std::string_view json, const Schema& schema);

Result<QueryRequest> DecodeQueryTree(std::string_view json, const Schema& schema);

}  // namespace bblib::protocol
