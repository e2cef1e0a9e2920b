#include "core/behavior.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/canonical.h"
#include "core/sha256.h"

namespace bblib {

const char* BehaviorKindName(BehaviorKind kind) {
  return kind == BehaviorKind::kParameter ? "parameter" : "graph";
}

Status ValidateName(const std::string& name, const std::string& field) {
  if (name.empty()) return Unprocessable("a name is required", field);
  if (name.size() > 200) return Unprocessable("names are at most 200 bytes", field);
  if (!IsValidUtf8(name)) return InvalidArgument("names must be valid UTF-8", field);
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == '/' || c == 0x7f) {
      return Unprocessable("names may not contain '/' or control characters", field);
    }
  }
  return Status::Ok();
}

Status Behavior::Validate() const {
  BBLIB_RETURN_IF_ERROR(ValidateName(name, "/name"));
  if (kind == BehaviorKind::kGraph) return graph.Validate().Prefixed("graph '" + name + "'");
  if (parameters.empty()) return Unprocessable("a parameter behavior needs parameters", "/parameters");
  for (const auto& [path, value] : parameters) {
    std::string field = "/parameters/" + path;
    for (char& c : field) {
      if (c == '.') c = '/';
    }
    if (path.empty() || path.front() == '.' || path.back() == '.' ||
        path.find("..") != std::string::npos) {
      return Unprocessable("malformed parameter path '" + path + "'", field);
    }
    if (!std::isfinite(value)) return InvalidArgument("parameters must be finite numbers", field);
    for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', dot + 1)) {
      if (parameters.count(path.substr(0, dot)) > 0) {
        return Unprocessable("'" + path.substr(0, dot) + "' is both a value and a group", field);
      }
    }
  }
  return Status::Ok();
}

Status Behavior::CheckRanges(const Schema& schema) const {
  if (kind != BehaviorKind::kParameter) return Status::Ok();
  for (const auto& [path, value] : parameters) {
    int index = schema.FindParameter(path);
    if (index < 0) continue;
    const auto& range = schema.parameters[static_cast<std::size_t>(index)];
    if (value < range.min || value > range.max) {
      return Unprocessable("parameter " + path + " = " + FormatNumber(value) + " is outside [" +
                               FormatNumber(range.min) + ", " + FormatNumber(range.max) + "]",
                           "/parameters/" + path);
    }
  }
  return Status::Ok();
}

namespace {

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

}  // namespace

std::string ParametersCanonicalJson(const ParameterMap& parameters) {
  // Walk the sorted paths, opening and closing groups as the shared prefix changes. std::map's
  // order on full paths differs from per-segment order ("a.b" vs "a_c"), so sort by segments.
  std::vector<std::pair<std::vector<std::string>, double>> entries;
  for (const auto& [path, value] : parameters) entries.emplace_back(Split(path), value);
  std::sort(entries.begin(), entries.end());
  std::string out = "{";
  std::vector<std::string> open;  // currently open groups
  bool first = true;
  for (const auto& [parts, value] : entries) {
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    while (open.size() > common) {
      out += "}";
      open.pop_back();
    }
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      if (!first) out += ",";
      out += JsonQuote(parts[i]) + ":{";
      open.push_back(parts[i]);
      first = true;
    }
    if (!first) out += ",";
    out += JsonQuote(parts.back()) + ":" + FormatNumber(value);
    first = false;
  }
  while (!open.empty()) {
    out += "}";
    open.pop_back();
  }
  out += "}";
  return out;
}

std::string Behavior::CanonicalJson() const {
  if (kind == BehaviorKind::kGraph) return "{\"graph\":" + graph.CanonicalJson() + ",\"type\":\"graph\"}";
  return "{\"parameters\":" + ParametersCanonicalJson(parameters) + ",\"type\":\"parameter\"}";
}

std::string Behavior::Hash() const { return Sha256Hex(CanonicalJson()); }

std::string RenamedName(const std::string& name, const std::string& hash) {
  return name + "~" + hash.substr(0, 8);
}

}  // namespace bblib
