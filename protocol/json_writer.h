// A streaming JSON writer for the hot encoders (query answers): it appends to one string, with
// no tree and no per-node allocation. The caller writes an object's keys in ascending byte
// order, so that the output equals what the tree encoders (nlohmann::json, whose objects are
// sorted maps) write for the same content: numbers in the same notation (fixed with ".0" for
// integral values while the decimal point lies within 15 digits, "0.000ddd" down to 1e-4,
// scientific "1e-05" / "1.5e+20" otherwise) with the shortest round-trip digits (the tree
// encoder's Grisu2 prints one more or another last digit for under 1 % of doubles; both read
// back as the same double), strings escaped the same way. Tested against the tree encoder. Internal to
// protocol/; not thread-safe (one writer per encoding).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace bblib::protocol {

// Appends `value` as JSON writes it (null when not finite, "0.0" for zero, "-0.0" for -0).
void AppendJsonNumber(std::string& out, double value);
// Appends `text` quoted and escaped (", \, \b, \f, \n, \r, \t, other control characters as
// \u00xx); bytes that are not valid UTF-8 become U+FFFD (names are validated when they enter
// the library, so answers never carry them).
void AppendJsonString(std::string& out, std::string_view text);

class JsonWriter {
 public:
  explicit JsonWriter(std::size_t reserve = 4096) { out_.reserve(reserve); }

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // An object member's key; the value follows.
  JsonWriter& Key(std::string_view key);
  JsonWriter& Value(double value);
  JsonWriter& Int(std::int64_t value);
  JsonWriter& String(std::string_view value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();
  // A complete JSON text written as it is (from a tree encoder).
  JsonWriter& Raw(std::string_view json);

  const std::string& str() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  void Separate();  // the comma before an array element or an object key

  std::string out_;
  std::vector<bool> first_;  // per open container: nothing written in it yet
  bool after_key_ = false;
};

}  // namespace bblib::protocol
