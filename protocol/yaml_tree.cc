#include "protocol/yaml_tree.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

#include "core/canonical.h"

namespace bblib::protocol {
namespace {

Status YamlError(const std::string& what, const YAML::Mark& mark, const std::string& label) {
  Status status = InvalidArgument("malformed YAML: " + what).With("file", label);
  if (mark.line >= 0) status = status.With("line", std::to_string(mark.line + 1));
  return status;
}

class Converter {
 public:
  Converter(const std::string& label, std::size_t max_nodes)
      : label_(label), max_nodes_(max_nodes) {}

  Status Convert(const YAML::Node& node, const std::string& field, int depth, Json* out) {
    if (depth > kMaxJsonDepth) {
      return Fail("nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels", node, field);
    }
    if (++nodes_ > max_nodes_) return Fail("too many nodes (alias expansion?)", node, field);
    switch (node.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null:
        *out = nullptr;
        return Status::Ok();
      case YAML::NodeType::Scalar:
        *out = YamlScalarToJson(node.Scalar(), IsQuoted(node));
        return Status::Ok();
      case YAML::NodeType::Sequence: {
        *out = Json::array();
        std::size_t index = 0;
        for (const auto& item : node) {
          Json value;
          BBLIB_RETURN_IF_ERROR(Convert(item, Pointer(field, index++), depth + 1, &value));
          out->push_back(std::move(value));
        }
        return Status::Ok();
      }
      case YAML::NodeType::Map: {
        *out = Json::object();
        for (const auto& entry : node) {
          if (!entry.first.IsScalar()) return Fail("map keys must be scalars", entry.first, field);
          const std::string& key = entry.first.Scalar();
          std::string child = Pointer(field, key);
          if (out->contains(key)) return Fail("duplicate key '" + key + "'", entry.first, child);
          Json value;
          BBLIB_RETURN_IF_ERROR(Convert(entry.second, child, depth + 1, &value));
          (*out)[key] = std::move(value);
        }
        return Status::Ok();
      }
    }
    return Status::Ok();
  }

 private:
  Status Fail(const std::string& what, const YAML::Node& node, const std::string& field) {
    Status status = InvalidArgument("malformed YAML: " + what, field).With("file", label_);
    if (node.Mark().line >= 0) status = status.With("line", std::to_string(node.Mark().line + 1));
    return status;
  }

  const std::string& label_;
  std::size_t max_nodes_;
  std::size_t nodes_ = 0;
};

bool IsInteger(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i >= s.size()) return false;
  for (; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return true;
}

std::string UnescapePointerToken(const std::string& token) {
  std::string out;
  for (std::size_t i = 0; i < token.size(); ++i) {
    if (token[i] == '~' && i + 1 < token.size()) {
      out.push_back(token[i + 1] == '1' ? '/' : '~');
      ++i;
    } else {
      out.push_back(token[i]);
    }
  }
  return out;
}

}  // namespace

bool IsQuoted(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  return tag == "!" || tag == "tag:yaml.org,2002:str";
}

Json YamlScalarToJson(const std::string& s, bool quoted) {
  if (quoted) return s;
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
  const char* end = s.data() + s.size();
  if (IsInteger(s)) {
    std::int64_t i = 0;
    auto [ptr, error] = std::from_chars(begin, end, i);
    if (error == std::errc() && ptr == end) return i;
  }
  if (s == ".inf" || s == ".Inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf") return -std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  // Decimal numbers only: from_chars also reads "inf" and "nan", which YAML spells differently.
  bool numeric = false;
  for (char c : s) {
    if (c >= '0' && c <= '9') numeric = true;
    if (!((c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+')) {
      return s;
    }
  }
  if (numeric) {
    double x = 0;
    auto [ptr, error] = std::from_chars(begin, end, x);
    if (ptr == end && (error == std::errc() || error == std::errc::result_out_of_range)) {
      if (error == std::errc::result_out_of_range) {
        return std::numeric_limits<double>::infinity();  // refused later as non-finite
      }
      return x;
    }
  }
  return s;
}

namespace {

// Walks the documents of a YAML stream without building nodes and says whether the parser
// keeps making progress. yaml-cpp 0.7's LoadAll loops forever (allocating) when its parser
// reports a document on a token it cannot consume: each "document" is a null at the same
// position (jbeder/yaml-cpp#1319; found here by fuzz_library_document, kept in its
// regressions/). A document that starts where the previous one started is that case.
class ProgressCheck : public YAML::EventHandler {
 public:
  // Returns the position at which the parser stopped advancing, or -1 when the stream ends.
  static int Run(const std::string& text) {
    std::istringstream input(text);
    YAML::Parser parser(input);
    ProgressCheck check;
    int previous = -1;
    while (parser.HandleNextDocument(check)) {
      if (check.start_ == previous) return check.start_;
      previous = check.start_;
    }
    return -1;
  }

  void OnDocumentStart(const YAML::Mark& mark) override { start_ = mark.pos; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

 private:
  int start_ = -1;
};

}  // namespace

Result<std::vector<YAML::Node>> LoadYamlDocuments(std::string_view text, const std::string& label) {
  // yaml-cpp 0.7's LoadAll can loop forever on malformed UTF-8 (found by fuzzing:
  // tests/fuzz/regressions/fuzz_library_document/yaml_loadall_hang.yml); YAML text is UTF-8.
  std::size_t bad = 0;
  if (!IsValidUtf8(text, &bad)) {
    std::size_t line = 1 + static_cast<std::size_t>(
                               std::count(text.begin(), text.begin() + static_cast<long>(bad), '\n'));
    return InvalidArgument("malformed YAML: not valid UTF-8 at byte " + std::to_string(bad))
        .With("file", label)
        .With("line", std::to_string(line));
  }
  try {
    const std::string copy(text);
    const int stuck = ProgressCheck::Run(copy);
    if (stuck >= 0) {
      std::size_t line = 1 + static_cast<std::size_t>(std::count(
                                 copy.begin(), copy.begin() + std::min<long>(stuck, static_cast<long>(copy.size())), '\n'));
      return InvalidArgument("malformed YAML: the parser cannot continue at byte " +
                             std::to_string(stuck))
          .With("file", label)
          .With("line", std::to_string(line));
    }
    return YAML::LoadAll(copy);
  } catch (const YAML::Exception& error) {
    return YamlError(error.msg, error.mark, label);
  } catch (const std::exception&) {  // not a parse error (no library text in answers)
    return InvalidArgument("malformed YAML: the document could not be parsed").With("file", label);
  }
}

Result<Json> YamlToJson(const YAML::Node& node, const std::string& label, std::size_t max_nodes) {
  try {
    Converter converter(label, max_nodes);
    Json out;
    BBLIB_RETURN_IF_ERROR(converter.Convert(node, "", 0, &out));
    return out;
  } catch (const YAML::Exception& error) {
    return YamlError(error.msg, error.mark, label);
  }
}

int YamlLineOf(const YAML::Node& root, const std::string& pointer) {
  try {
    YAML::Node node = root;
    int line = node.Mark().line;
    std::size_t start = 1;
    while (start <= pointer.size() && !pointer.empty()) {
      std::size_t slash = pointer.find('/', start);
      std::string token = UnescapePointerToken(
          pointer.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
      YAML::Node next;
      if (node.IsMap()) {
        for (const auto& entry : node) {
          if (entry.first.IsScalar() && entry.first.Scalar() == token) {
            next = entry.second;
            if (next.Mark().line < 0) line = entry.first.Mark().line;
            break;
          }
        }
      } else if (node.IsSequence() && IsInteger(token)) {
        std::size_t index = std::stoul(token);
        if (index < node.size()) next = node[index];
      }
      if (!next.IsDefined()) break;
      node = next;
      if (node.Mark().line >= 0) line = node.Mark().line;
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
    return line >= 0 ? line + 1 : 0;
  } catch (const std::exception&) {
    return 0;
  }
}

Status LocateInYaml(const Status& status, const YAML::Node& root, const std::string& label) {
  if (status.ok()) return status;
  Status out = status.With("file", label);
  auto field = status.details().find("field");
  if (field != status.details().end()) {
    int line = YamlLineOf(root, field->second);
    if (line > 0) out = out.With("line", std::to_string(line));
  }
  return out;
}

}  // namespace bblib::protocol
