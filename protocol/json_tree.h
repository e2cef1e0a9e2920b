// Internal to protocol/: the nlohmann-json tree, strict parsing and typed, non-throwing field
// access that names the offending field as a JSON pointer. Other components never include this
// header (tests/check_layering.sh: protocol/ is the only nlohmann user); they use the text-level
// codecs of json_codec.h. Thread-safe (pure functions).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/status.h"

namespace bblib::protocol {

using Json = nlohmann::json;

// Nesting deeper than this is refused while parsing (nlohmann 3.11.2 recurses when copying and
// dumping, so a deep document must never become a tree).
inline constexpr int kMaxJsonDepth = 64;

// Parses JSON text strictly: one value, no trailing data, no duplicate keys, nesting at most
// kMaxJsonDepth. Errors are kInvalidArgument with details "line"/"column" or "field".
Result<Json> ParseJson(std::string_view text);

// Dumps a tree (sorted keys, shortest round-trip numbers, UTF-8 kept, invalid UTF-8 replaced).
std::string DumpJson(const Json& tree, int indent = -1);

// JSON pointer building: Pointer("/a", "b/c") = "/a/b~1c".
std::string Pointer(const std::string& base, std::string_view token);
std::string Pointer(const std::string& base, std::size_t index);

// How lenient scalar reads are: trees converted from YAML may hold plain scalars such as
// `unit: 1`, which read as numbers; string fields of such trees accept integers.
struct ReadOptions {
  bool from_yaml = false;
};

const char* JsonTypeName(const Json& value);

// Every accessor below reports a wrong type as kInvalidArgument naming `field`.
Status ExpectObject(const Json& value, const std::string& field);
Status ExpectArray(const Json& value, const std::string& field, std::size_t max_size);
// Refuses keys outside `allowed` (kInvalidArgument "unknown field").
Status CheckKeys(const Json& object, const std::string& field,
                 std::initializer_list<std::string_view> allowed);

// A required member: kInvalidArgument "missing field" when absent.
Result<const Json*> Member(const Json& object, std::string_view key, const std::string& field);
// An optional member: nullptr when absent (or null when `null_is_absent`).
const Json* OptionalMember(const Json& object, std::string_view key, bool null_is_absent = true);

Result<std::string> AsString(const Json& value, const std::string& field, const ReadOptions& = {});
// A finite number (integers included).
Result<double> AsNumber(const Json& value, const std::string& field);
// An integer in [min, max]; an integral float (53.0) is accepted, 3.9 and -5 for min 0 are not.
Result<std::int64_t> AsInteger(const Json& value, const std::string& field, std::int64_t min,
                               std::int64_t max);
Result<bool> AsBool(const Json& value, const std::string& field);

// Member shortcuts: required (error when absent) and optional (`*out` kept when absent).
Result<std::string> GetString(const Json& object, std::string_view key, const std::string& base,
                              const ReadOptions& = {});
Result<double> GetNumber(const Json& object, std::string_view key, const std::string& base);
Status GetOptionalString(const Json& object, std::string_view key, const std::string& base,
                         std::string* out, const ReadOptions& = {});
Status GetOptionalNumber(const Json& object, std::string_view key, const std::string& base,
                         double* out);
Status GetOptionalInteger(const Json& object, std::string_view key, const std::string& base,
                          std::int64_t min, std::int64_t max, std::int64_t* out);
Status GetOptionalStrings(const Json& object, std::string_view key, const std::string& base,
                          std::vector<std::string>* out, const ReadOptions& = {});

}  // namespace bblib::protocol
