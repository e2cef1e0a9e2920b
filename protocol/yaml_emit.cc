// The deterministic YAML writer of yaml_tree.h: block maps and sequences, strings plain where
// safe, numbers in their shortest round-trip form.
#include <cctype>
#include <cmath>
#include <string>

#include "core/canonical.h"
#include "protocol/yaml_tree.h"

namespace bblib::protocol {
namespace {

void EmitString(const std::string& text, std::string* out) { *out += YamlString(text); }

void EmitScalar(const Json& value, std::string* out) {
  switch (value.type()) {
    case Json::value_t::null:
      *out += "null";
      break;
    case Json::value_t::boolean:
      *out += value.get<bool>() ? "true" : "false";
      break;
    case Json::value_t::number_integer:
      *out += std::to_string(value.get<std::int64_t>());
      break;
    case Json::value_t::number_unsigned:
      *out += std::to_string(value.get<std::uint64_t>());
      break;
    case Json::value_t::number_float: {
      double x = value.get<double>();
      if (x == 0 && std::signbit(x)) {
        *out += "-0.0";
      } else if (std::isfinite(x)) {
        *out += FormatNumber(x);
      } else {
        *out += std::isnan(x) ? ".nan" : (x > 0 ? ".inf" : "-.inf");
      }
      break;
    }
    case Json::value_t::string:
      EmitString(value.get<std::string>(), out);
      break;
    default:
      *out += "null";
      break;
  }
}

bool IsEmptyContainer(const Json& value) {
  return (value.is_object() || value.is_array()) && value.empty();
}

void EmitMap(const Json& map, int indent, bool first_inline, std::string* out);
void EmitSequence(const Json& sequence, int indent, std::string* out);

// Writes `value` after a "key:" that is already on the line.
void EmitAfterKey(const Json& value, int indent, std::string* out) {
  if (IsEmptyContainer(value)) {
    *out += value.is_object() ? " {}\n" : " []\n";
  } else if (value.is_object()) {
    *out += "\n";
    EmitMap(value, indent + 2, false, out);
  } else if (value.is_array()) {
    *out += "\n";
    EmitSequence(value, indent + 2, out);
  } else {
    *out += " ";
    EmitScalar(value, out);
    *out += "\n";
  }
}

// Block map; with `first_inline` the first key continues a "- " already written.
void EmitMap(const Json& map, int indent, bool first_inline, std::string* out) {
  bool first = true;
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!(first && first_inline)) *out += std::string(static_cast<std::size_t>(indent), ' ');
    first = false;
    EmitString(it.key(), out);
    *out += ":";
    EmitAfterKey(it.value(), indent, out);
  }
}

void EmitSequence(const Json& sequence, int indent, std::string* out) {
  for (const auto& item : sequence) {
    *out += std::string(static_cast<std::size_t>(indent), ' ') + "-";
    if (item.is_object() && !item.empty()) {
      *out += " ";
      EmitMap(item, indent + 2, true, out);
    } else if (item.is_array() && !item.empty()) {
      *out += "\n";
      EmitSequence(item, indent + 2, out);
    } else if (IsEmptyContainer(item)) {
      *out += item.is_object() ? " {}\n" : " []\n";
    } else {
      *out += " ";
      EmitScalar(item, out);
      *out += "\n";
    }
  }
}

}  // namespace

std::string EmitYaml(const Json& tree) {
  std::string out;
  if (IsEmptyContainer(tree)) return tree.is_object() ? "{}\n" : "[]\n";
  if (tree.is_object()) {
    EmitMap(tree, 0, false, &out);
  } else if (tree.is_array()) {
    EmitSequence(tree, 0, &out);
  } else {
    EmitScalar(tree, &out);
    out += "\n";
  }
  return out;
}

std::string YamlString(const std::string& text) {
  bool plain = !text.empty() && text.front() != ' ' && text.back() != ' ';
  for (char c : text) {
    auto byte = static_cast<unsigned char>(c);
    plain =
        plain && (std::isalnum(byte) || c == '_' || c == '.' || c == '/' || c == ' ' || c == '-' ||
                  c == '~' || c == '%' || c == '(' || c == ')' || c == '+' || byte >= 0x80);
  }
  if (plain && (text.front() == '-' || text.front() == '~' || text.front() == '%')) plain = false;
  // Spellings other YAML readers (YAML 1.1) take for booleans are quoted too.
  static const char* kReserved[] = {"y",  "Y",  "n",  "N",  "yes", "Yes", "YES", "no",
                                    "No", "NO", "on", "On", "ON",  "off", "Off", "OFF"};
  for (const char* word : kReserved) plain = plain && text != word;
  if (plain && !YamlScalarToJson(text, false).is_string()) plain = false;
  return plain ? text : JsonQuote(text);
}

}  // namespace bblib::protocol
