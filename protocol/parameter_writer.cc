#include "protocol/parameter_writer.h"

#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/codec_tree.h"
#include "protocol/json_tree.h"

namespace bblib::protocol {
namespace {

// A choice's parameters as DumpJson(EncodeParameters(parameters)) writes them
// (protocol/behavior_codec.cc), without building the tree:
// - the paths nest by their dots ("a.b" is member "b" of object "a"), and every level is an
//   object with its keys in ascending byte order (nlohmann's std::map), so the flat map's order
//   is not the output's ("a-x" sorts before "a.b" but the key "a" before "a-x");
// - a path that is both a value and a group ("a" and "a.b"): the value is assigned first
//   ("a" < "a.b" in the map), so the group's paths find a number and are dropped, as in the
//   tree encoder; no empty object is ever created below the top level;
// - numbers in nlohmann's own digits (its Grisu2 `detail::to_chars`, what `dump` calls for a
//   double; "null" when not finite), which differ from AppendJsonNumber's for a few doubles.
// Paths with a byte that nlohmann would escape or check as UTF-8 (outside 0x20-0x7e, '"', '\\')
// go to the tree encoder itself.
struct ParameterEntry {
  std::string_view rest;  // the path below the current level
  double value = 0;
};

std::string_view FirstSegment(std::string_view rest) {
  return rest.substr(0, rest.find('.'));  // the whole rest for a leaf
}

void AppendParameterNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char text[64];  // nlohmann's serializer buffer
  char* end = nlohmann::detail::to_chars(text, text + sizeof(text), value);
  out.append(text, end);
}

// Writes the object made of entries [begin, end), all below one level, in flat-map order.
void AppendParameterLevel(std::string& out, std::vector<ParameterEntry>& entries,
                          std::size_t begin, std::size_t end) {
  // Stable by first segment: within a segment the entries keep the map's order, so a value
  // comes before the group paths it hides (insertion sort: a level holds a few entries).
  for (std::size_t i = begin + 1; i < end; ++i) {
    ParameterEntry moving = entries[i];
    const std::string_view key = FirstSegment(moving.rest);
    std::size_t j = i;
    for (; j > begin && key < FirstSegment(entries[j - 1].rest); --j) entries[j] = entries[j - 1];
    entries[j] = moving;
  }
  out.push_back('{');
  for (std::size_t g = begin; g < end;) {
    const std::string_view key = FirstSegment(entries[g].rest);
    std::size_t group_end = g + 1;
    while (group_end < end && FirstSegment(entries[group_end].rest) == key) ++group_end;
    if (g > begin) out.push_back(',');
    out.push_back('"');
    out.append(key);
    out += "\":";
    if (entries[g].rest.size() == key.size()) {
      AppendParameterNumber(out, entries[g].value);  // a value hides the rest of its group
    } else {
      for (std::size_t i = g; i < group_end; ++i) entries[i].rest.remove_prefix(key.size() + 1);
      AppendParameterLevel(out, entries, g, group_end);
    }
    g = group_end;
  }
  out.push_back('}');
}

}  // namespace

void AppendParameters(std::string& out, const std::map<std::string, double>& parameters) {
  std::vector<ParameterEntry> entries;
  entries.reserve(parameters.size());
  for (const auto& [path, value] : parameters) {
    for (char c : path) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte < 0x20 || byte >= 0x7f || byte == '"' || byte == '\\') {
        out += DumpJson(EncodeParameters(parameters));
        return;
      }
    }
    entries.push_back({path, value});
  }
  AppendParameterLevel(out, entries, 0, entries.size());
}

}  // namespace bblib::protocol
