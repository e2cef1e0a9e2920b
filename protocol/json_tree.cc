#include "protocol/json_tree.h"

#include <cmath>
#include <set>
#include <vector>

namespace bblib::protocol {
namespace {

// Thrown from the parser callback to stop parsing at once; caught in ParseJson.
struct ParseStop {
  std::string message;
};

std::string StripNlohmannPrefix(const std::string& what) {
  // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error while
  // parsing value - invalid literal; last read: 'tru,'" -> "parse error at line 1, column 2:
  // syntax error while parsing value - invalid literal": the library's tag goes, and so does its
  // quote of the input (raw bytes of the body, not always valid UTF-8).
  std::size_t close = what.find("] ");
  std::string out = close == std::string::npos ? what : what.substr(close + 2);
  std::size_t quote = out.find("; last read:");
  if (quote != std::string::npos) out.resize(quote);
  return out;
}

}  // namespace

Result<Json> ParseJson(std::string_view text) {
  std::vector<std::set<std::string>> keys;  // the keys seen in each open object
  // Where the parser is, as a JSON Pointer's tokens: each open container's current key or
  // element index, so an error inside a value (a number that overflows a double) names it.
  struct Place {
    bool array = false;
    std::string key;
    std::size_t index = 0;
  };
  std::vector<Place> places;
  auto element_done = [&places] {
    if (!places.empty() && places.back().array) ++places.back().index;
  };
  Json::parser_callback_t callback = [&](int depth, Json::parse_event_t event,
                                         Json& parsed) -> bool {
    if (depth > kMaxJsonDepth) {
      throw ParseStop{"nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels"};
    }
    switch (event) {
      case Json::parse_event_t::object_start:
        keys.emplace_back();
        places.push_back(Place{});
        break;
      case Json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        if (!places.empty()) places.pop_back();
        element_done();
        break;
      case Json::parse_event_t::array_start:
        places.push_back(Place{true, "", 0});
        break;
      case Json::parse_event_t::array_end:
        if (!places.empty()) places.pop_back();
        element_done();
        break;
      case Json::parse_event_t::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second) {
          throw ParseStop{"duplicate key '" + parsed.get<std::string>() + "'"};
        }
        if (!places.empty()) places.back().key = parsed.get<std::string>();
        break;
      case Json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  };
  auto here = [&places] {
    std::string pointer;
    for (const Place& place : places) {
      pointer = place.array ? Pointer(pointer, place.index) : Pointer(pointer, place.key);
    }
    return pointer;
  };
  try {
    Json tree = Json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/true,
                            /*ignore_comments=*/false);
    return tree;
  } catch (const ParseStop& stop) {
    return InvalidArgument("malformed JSON: " + stop.message);
  } catch (const Json::parse_error& error) {
    Status status = InvalidArgument("malformed JSON: " + StripNlohmannPrefix(error.what()))
                        .With("byte", std::to_string(error.byte));
    return places.empty() ? status : status.With("field", here());
  } catch (const Json::out_of_range& error) {  // "number overflow parsing '1e999'"
    return InvalidArgument("malformed JSON: " + StripNlohmannPrefix(error.what()))
        .With("field", here());
  } catch (const std::exception&) {
    return InvalidArgument("malformed JSON: the document could not be parsed");
  }
}

std::string DumpJson(const Json& tree, int indent) {
  try {
    return tree.dump(indent, ' ', false, Json::error_handler_t::replace);
  } catch (const std::exception&) {
    return "null";  // unreachable with error_handler_t::replace
  }
}

std::string Pointer(const std::string& base, std::string_view token) {
  std::string out = base + "/";
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string Pointer(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

const char* JsonTypeName(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

namespace {

Status WrongType(const Json& value, const char* expected, const std::string& field) {
  return InvalidArgument(std::string("expected ") + expected + ", got " + JsonTypeName(value),
                         field);
}

}  // namespace

Status ExpectObject(const Json& value, const std::string& field) {
  if (!value.is_object()) return WrongType(value, "an object", field);
  return Status::Ok();
}

Status ExpectArray(const Json& value, const std::string& field, std::size_t max_size) {
  if (!value.is_array()) return WrongType(value, "an array", field);
  if (value.size() > max_size) {
    return Status(StatusCode::kTooLarge,
                  "more than " + std::to_string(max_size) + " elements (" +
                      std::to_string(value.size()) + ")",
                  {{"field", field}});
  }
  return Status::Ok();
}

Status CheckKeys(const Json& object, const std::string& field,
                 std::initializer_list<std::string_view> allowed) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (std::string_view name : allowed) known = known || it.key() == name;
    if (!known)
      return InvalidArgument("unknown field '" + it.key() + "'", Pointer(field, it.key()));
  }
  return Status::Ok();
}

Result<const Json*> Member(const Json& object, std::string_view key, const std::string& field) {
  auto it = object.find(key);
  if (it == object.end()) {
    return InvalidArgument("missing field '" + std::string(key) + "'", Pointer(field, key));
  }
  return &*it;
}

const Json* OptionalMember(const Json& object, std::string_view key, bool null_is_absent) {
  auto it = object.find(key);
  if (it == object.end() || (null_is_absent && it->is_null())) return nullptr;
  return &*it;
}

Result<std::string> AsString(const Json& value, const std::string& field,
                             const ReadOptions& options) {
  if (value.is_string()) return value.get<std::string>();
  if (options.from_yaml && value.is_number_integer()) {
    return value.is_number_unsigned() ? std::to_string(value.get<std::uint64_t>())
                                      : std::to_string(value.get<std::int64_t>());
  }
  return WrongType(value, "a string", field);
}

Result<double> AsNumber(const Json& value, const std::string& field) {
  if (!value.is_number()) return WrongType(value, "a number", field);
  double x = value.get<double>();
  if (!std::isfinite(x)) return InvalidArgument("numbers must be finite", field);
  return x;
}

Result<std::int64_t> AsInteger(const Json& value, const std::string& field, std::int64_t min,
                               std::int64_t max) {
  std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (value.is_number_unsigned()) {
    std::uint64_t u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(max)) {
      return InvalidArgument("expected an integer in " + range, field);
    }
    return static_cast<std::int64_t>(u);
  }
  if (value.is_number_integer()) {
    std::int64_t i = value.get<std::int64_t>();
    if (i < min || i > max) return InvalidArgument("expected an integer in " + range, field);
    return i;
  }
  if (value.is_number_float()) {
    double x = value.get<double>();
    // 2^63 bounds the exact int64 range of doubles.
    if (!std::isfinite(x) || std::floor(x) != x || x < -9.2e18 || x > 9.2e18) {
      return InvalidArgument("expected an integer, got " + value.dump(), field);
    }
    auto i = static_cast<std::int64_t>(x);
    if (i < min || i > max) return InvalidArgument("expected an integer in " + range, field);
    return i;
  }
  return WrongType(value, "an integer", field);
}

Result<bool> AsBool(const Json& value, const std::string& field) {
  if (!value.is_boolean()) return WrongType(value, "a boolean", field);
  return value.get<bool>();
}

Result<std::string> GetString(const Json& object, std::string_view key, const std::string& base,
                              const ReadOptions& options) {
  BBLIB_ASSIGN_OR_RETURN(const Json* member, Member(object, key, base));
  return AsString(*member, Pointer(base, key), options);
}

Result<double> GetNumber(const Json& object, std::string_view key, const std::string& base) {
  BBLIB_ASSIGN_OR_RETURN(const Json* member, Member(object, key, base));
  return AsNumber(*member, Pointer(base, key));
}

Status GetOptionalString(const Json& object, std::string_view key, const std::string& base,
                         std::string* out, const ReadOptions& options) {
  const Json* member = OptionalMember(object, key);
  if (member == nullptr) return Status::Ok();
  BBLIB_ASSIGN_OR_RETURN(*out, AsString(*member, Pointer(base, key), options));
  return Status::Ok();
}

Status GetOptionalNumber(const Json& object, std::string_view key, const std::string& base,
                         double* out) {
  const Json* member = OptionalMember(object, key);
  if (member == nullptr) return Status::Ok();
  BBLIB_ASSIGN_OR_RETURN(*out, AsNumber(*member, Pointer(base, key)));
  return Status::Ok();
}

Status GetOptionalInteger(const Json& object, std::string_view key, const std::string& base,
                          std::int64_t min, std::int64_t max, std::int64_t* out) {
  const Json* member = OptionalMember(object, key);
  if (member == nullptr) return Status::Ok();
  BBLIB_ASSIGN_OR_RETURN(*out, AsInteger(*member, Pointer(base, key), min, max));
  return Status::Ok();
}

Status GetOptionalStrings(const Json& object, std::string_view key, const std::string& base,
                          std::vector<std::string>* out, const ReadOptions& options) {
  const Json* member = OptionalMember(object, key);
  if (member == nullptr) return Status::Ok();
  std::string field = Pointer(base, key);
  BBLIB_RETURN_IF_ERROR(ExpectArray(*member, field, 1000));
  out->clear();
  for (std::size_t i = 0; i < member->size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(std::string item, AsString((*member)[i], Pointer(field, i), options));
    out->push_back(std::move(item));
  }
  return Status::Ok();
}

}  // namespace bblib::protocol
