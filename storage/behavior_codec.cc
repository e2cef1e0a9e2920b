#include "storage/behavior_codec.h"

#include <charconv>
#include <map>
#include <memory>
#include <vector>

namespace bblib {

namespace {

// A parsed JSON value of the canonical form.
struct Value {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject } type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<Value> items;
  std::vector<std::pair<std::string, Value>> members;

  const Value* Get(const std::string& key) const {
    for (const auto& [name, value] : members) {
      if (name == key) return &value;
    }
    return nullptr;
  }
};

class Reader {
 public:
  explicit Reader(const std::string& text) : text_(text) {}

  bool ParseDocument(Value* out) { return Parse(out, 0) && pos_ == text_.size(); }

 private:
  bool Parse(Value* out, int depth) {
    if (depth > 64 || pos_ >= text_.size()) return false;
    char c = text_[pos_];
    if (c == '{') return ParseObject(out, depth);
    if (c == '[') return ParseArray(out, depth);
    if (c == '"') {
      out->type = Value::Type::kString;
      return ParseString(&out->text);
    }
    if (Literal("true")) {
      out->type = Value::Type::kBool;
      out->boolean = true;
      return true;
    }
    if (Literal("false")) {
      out->type = Value::Type::kBool;
      return true;
    }
    if (Literal("null")) return true;
    out->type = Value::Type::kNumber;
    auto [end, error] = std::from_chars(text_.data() + pos_, text_.data() + text_.size(),
                                        out->number);
    if (error != std::errc()) return false;
    pos_ = static_cast<std::size_t>(end - text_.data());
    return true;
  }

  bool Literal(const char* word) {
    std::string_view w(word);
    if (text_.compare(pos_, w.size(), w) != 0) return false;
    pos_ += w.size();
    return true;
  }

  bool ParseString(std::string* out) {
    ++pos_;  // opening quote
    while (pos_ < text_.size()) {
      char c = text_[pos_++];
      if (c == '"') return true;
      if (c != '\\') {
        out->push_back(c);
        continue;
      }
      if (pos_ >= text_.size()) return false;
      char e = text_[pos_++];
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {  // JsonQuote writes \u00XX for control bytes only
          if (pos_ + 4 > text_.size()) return false;
          unsigned code = 0;
          auto [end, error] = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4, code, 16);
          if (error != std::errc() || end != text_.data() + pos_ + 4 || code > 0x7f) return false;
          out->push_back(static_cast<char>(code));
          pos_ += 4;
          break;
        }
        default: return false;
      }
    }
    return false;
  }

  bool ParseArray(Value* out, int depth) {
    out->type = Value::Type::kArray;
    ++pos_;
    if (pos_ < text_.size() && text_[pos_] == ']') return ++pos_, true;
    while (true) {
      out->items.emplace_back();
      if (!Parse(&out->items.back(), depth + 1)) return false;
      if (pos_ >= text_.size()) return false;
      char c = text_[pos_++];
      if (c == ']') return true;
      if (c != ',') return false;
    }
  }

  bool ParseObject(Value* out, int depth) {
    out->type = Value::Type::kObject;
    ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '}') return ++pos_, true;
    while (true) {
      if (pos_ >= text_.size() || text_[pos_] != '"') return false;
      std::string key;
      if (!ParseString(&key)) return false;
      if (pos_ >= text_.size() || text_[pos_++] != ':') return false;
      out->members.emplace_back(std::move(key), Value());
      if (!Parse(&out->members.back().second, depth + 1)) return false;
      if (pos_ >= text_.size()) return false;
      char c = text_[pos_++];
      if (c == '}') return true;
      if (c != ',') return false;
    }
  }

  const std::string& text_;
  std::size_t pos_ = 0;
};

bool Flatten(const Value& group, const std::string& prefix, ParameterMap* out) {
  if (group.type != Value::Type::kObject) return false;
  for (const auto& [key, value] : group.members) {
    std::string path = prefix.empty() ? key : prefix + "." + key;
    if (value.type == Value::Type::kNumber) {
      (*out)[path] = value.number;
    } else if (!Flatten(value, path, out)) {
      return false;
    }
  }
  return true;
}

double Number(const Value* v) { return v != nullptr ? v->number : 0; }

bool DecodeGraph(const Value& form, Graph* graph) {
  const Value* nodes = form.Get("nodes");
  const Value* edges = form.Get("edges");
  if (nodes == nullptr || edges == nullptr) return false;
  for (const Value& n : nodes->items) {
    GraphNode node;
    node.id = static_cast<std::int64_t>(Number(n.Get("id")));
    if (const Value* name = n.Get("name")) node.name = name->text;
    if (const Value* type = n.Get("type")) node.type = type->text;
    if (const Value* sub = n.Get("subgraph")) node.subgraph = sub->text;
    if (const Value* inputs = n.Get("inputs")) {
      for (const Value& in : inputs->items) {
        GraphInput port;
        port.bias = Number(in.Get("bias"));
        port.default_value = Number(in.Get("default"));
        if (const Value* name = in.Get("name")) port.name = name->text;
        const Value* merge = in.Get("merge");
        if (merge == nullptr || !ParseMergeType(merge->text, &port.merge)) return false;
        node.inputs.push_back(port);
      }
    }
    if (const Value* outputs = n.Get("outputs")) {
      for (const Value& out : outputs->items) node.outputs.push_back(out.text);
    }
    graph->nodes.push_back(std::move(node));
  }
  for (const Value& e : edges->items) {
    GraphEdge edge;
    edge.from_node = static_cast<std::int64_t>(Number(e.Get("from")));
    edge.from_output = static_cast<int>(Number(e.Get("from_output")));
    edge.to_node = static_cast<std::int64_t>(Number(e.Get("to")));
    edge.to_input = static_cast<int>(Number(e.Get("to_input")));
    edge.weight = Number(e.Get("weight"));
    const Value* ignore = e.Get("ignore_for_sort");
    edge.ignore_for_sort = ignore != nullptr && ignore->boolean;
    graph->edges.push_back(edge);
  }
  return true;
}

}  // namespace

Result<Behavior> DecodeCanonicalBehavior(const std::string& canonical, const std::string& hash,
                                         const std::string& what) {
  Value root;
  Behavior behavior;
  bool ok = Reader(canonical).ParseDocument(&root) && root.type == Value::Type::kObject;
  const Value* type = ok ? root.Get("type") : nullptr;
  if (type != nullptr && type->text == "parameter" && root.Get("parameters") != nullptr) {
    behavior.kind = BehaviorKind::kParameter;
    ok = Flatten(*root.Get("parameters"), "", &behavior.parameters);
  } else if (type != nullptr && type->text == "graph" && root.Get("graph") != nullptr) {
    behavior.kind = BehaviorKind::kGraph;
    ok = DecodeGraph(*root.Get("graph"), &behavior.graph);
  } else {
    ok = false;
  }
  if (!ok || behavior.Hash() != hash) {
    return DataLoss(what + " is damaged: its stored form does not match its content hash");
  }
  return behavior;
}

}  // namespace bblib
