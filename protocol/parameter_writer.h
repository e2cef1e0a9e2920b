// AppendParameters: a choice's parameters written straight into a string, byte for byte as the
// tree encoder writes them (DumpJson(EncodeParameters(parameters)), protocol/behavior_codec.cc),
// without building the tree. EncodeAnswer (protocol/query_answer_writer.cc) writes a choice's
// "parameters" with it; tests/protocol/answer_writer_test.cc compares the two encoders.
// Internal to protocol/; thread-safe (a pure function of its arguments).
#pragma once

#include <map>
#include <string>

namespace bblib::protocol {

// Appends the JSON object of `parameters` (dotted paths nested, keys in ascending byte order at
// every level, numbers in nlohmann's digits, "null" when not finite).
void AppendParameters(std::string& out, const std::map<std::string, double>& parameters);

}  // namespace bblib::protocol
