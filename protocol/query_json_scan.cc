// ScanQuery (protocol/query_json_scan.h): a strict one-pass reader of the query body. Every
// check mirrors one in query_json.cc's tree decoder; where the two could differ, the scanner
// gives up and the tree decoder answers.
#include "protocol/query_json_scan.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/experience.h"

namespace bblib::protocol {
namespace {

constexpr std::int64_t kMaxK = 10000;  // query_json.cc's kMaxK
constexpr std::size_t kMaxSetups = 1000;

// A number token as nlohmann 3.11.2's lexer classifies it: without fraction and exponent, an
// integer (signed when it starts with '-', unsigned otherwise), else a float.
struct Number {
  enum class Type { kSigned, kUnsigned, kFloat } type = Type::kFloat;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  double d = 0;

  // nlohmann's get<double>(): a static_cast of the stored value.
  double AsDouble() const {
    switch (type) {
      case Type::kSigned: return static_cast<double>(i);
      case Type::kUnsigned: return static_cast<double>(u);
      case Type::kFloat: break;
    }
    return d;
  }
};

// The text cursor. Every method returns false when the text does not continue as asked; the
// caller then gives up.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : p_(text.data()), end_(text.data() + text.size()) {}

  // RFC 8259 whitespace, as nlohmann's lexer skips it.
  void SkipSpace() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
  }
  bool Consume(char c) {
    SkipSpace();
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    return false;
  }
  bool AtEnd() {
    SkipSpace();
    return p_ == end_;
  }
  // Whether the next value is null (consumed) or true/false (consumed, `*value` set).
  bool Null() { return Word("null"); }
  bool Bool(bool* value) {
    if (Word("true")) {
      *value = true;
      return true;
    }
    if (Word("false")) {
      *value = false;
      return true;
    }
    return false;
  }
  bool PeekObject() {
    SkipSpace();
    return p_ < end_ && *p_ == '{';
  }

  // A string of printable ASCII without escapes (the bytes between the quotes).
  bool String(std::string_view* out) {
    SkipSpace();
    if (p_ >= end_ || *p_ != '"') return false;
    const char* start = ++p_;
    while (p_ < end_) {
      auto c = static_cast<unsigned char>(*p_);
      if (c == '"') {
        *out = std::string_view(start, static_cast<std::size_t>(p_ - start));
        ++p_;
        return true;
      }
      if (c < 0x20 || c >= 0x80 || c == '\\') return false;
      ++p_;
    }
    return false;
  }

  // RFC 8259's number grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
  bool ParseNumber(Number* out) {
    SkipSpace();
    const char* start = p_;
    if (p_ < end_ && *p_ == '-') ++p_;
    if (p_ >= end_) return false;
    if (*p_ == '0') {
      ++p_;
    } else if (*p_ >= '1' && *p_ <= '9') {
      SkipDigits();
    } else {
      return false;
    }
    bool is_float = false;
    if (p_ < end_ && *p_ == '.') {
      is_float = true;
      ++p_;
      if (!SkipDigits()) return false;
    }
    if (p_ < end_ && (*p_ == 'e' || *p_ == 'E')) {
      is_float = true;
      ++p_;
      if (p_ < end_ && (*p_ == '+' || *p_ == '-')) ++p_;
      if (!SkipDigits()) return false;
    }
    // nlohmann converts with strtoll / strtoull / strtod; from_chars rounds floats the same way
    // (correctly). An integer out of range (nlohmann then reads a float) and a float that
    // overflows or underflows (strtod's ERANGE) give up.
    std::from_chars_result r{};
    if (is_float) {
      out->type = Number::Type::kFloat;
      r = std::from_chars(start, p_, out->d);
    } else if (*start == '-') {
      out->type = Number::Type::kSigned;
      r = std::from_chars(start, p_, out->i);
    } else {
      out->type = Number::Type::kUnsigned;
      r = std::from_chars(start, p_, out->u);
    }
    return r.ec == std::errc() && r.ptr == p_ && std::isfinite(out->AsDouble());
  }

 private:
  bool Word(std::string_view word) {
    SkipSpace();
    if (static_cast<std::size_t>(end_ - p_) < word.size() ||
        std::string_view(p_, word.size()) != word) {
      return false;
    }
    p_ += word.size();
    return true;
  }
  bool SkipDigits() {
    const char* start = p_;
    while (p_ < end_ && *p_ >= '0' && *p_ <= '9') ++p_;
    return p_ > start;
  }

  const char* p_;
  const char* end_;
};

// json_tree.cc's AsInteger(value, field, min, max), accepting only.
bool ToInteger(const Number& n, std::int64_t min, std::int64_t max, std::int64_t* out) {
  switch (n.type) {
    case Number::Type::kUnsigned:
      if (n.u > static_cast<std::uint64_t>(max)) return false;
      *out = static_cast<std::int64_t>(n.u);
      break;
    case Number::Type::kSigned:
      *out = n.i;
      break;
    case Number::Type::kFloat:
      if (!std::isfinite(n.d) || std::floor(n.d) != n.d || n.d < -9.2e18 || n.d > 9.2e18) {
        return false;
      }
      *out = static_cast<std::int64_t>(n.d);
      break;
  }
  return *out >= min && *out <= max;
}

// Whether NormalizeFeatureName(name) == name: no byte it lowercases or turns into '_' (ASCII
// only, so that tolower is the identity in any locale), no leading, trailing or doubled '_'.
bool IsNormalized(std::string_view name) {
  if (!name.empty() && (name.front() == '_' || name.back() == '_')) return false;
  char previous = 0;
  for (char c : name) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x80 || (c >= 'A' && c <= 'Z') || c == ' ' || c == '-' || c == '\t' ||
        (c == '_' && previous == '_')) {
      return false;
    }
    previous = c;
  }
  return true;
}

// Schema::FindState / FindPerformance with each name and alias normalized once per query
// instead of once per looked-up key: the first feature (in schema order) whose normalized name
// or alias equals the normalized key. Names that are already normalized (the usual case) are
// compared in place, without a copy.
// One per thread and kind of feature, remade for each query (Reset), its vectors keeping their
// capacity: no allocation per query once a thread has seen the schema's size.
class FeatureNames {
 public:
  FeatureNames() = default;
  FeatureNames(const FeatureNames&) = delete;
  FeatureNames& operator=(const FeatureNames&) = delete;

  template <typename Feature>
  void Reset(const std::vector<Feature>& features) {
    std::size_t count = 0;
    for (const auto& f : features) count += 1 + f.aliases.size();
    owned_.clear();
    keys_.clear();
    owned_.reserve(count);  // keys_ point into owned_: no reallocation
    keys_.reserve(count);
    for (std::size_t i = 0; i < features.size(); ++i) {
      Add(features[i].name, i);
      for (const auto& alias : features[i].aliases) Add(alias, i);
    }
  }

  // Whether a feature matches `raw`; its index in `*index`.
  bool Find(std::string_view raw, std::size_t* index) const {
    std::string normalized;
    std::string_view key = raw;
    if (!IsNormalized(raw)) {
      normalized = NormalizeFeatureName(raw);
      key = normalized;
    }
    for (const auto& [name, i] : keys_) {
      if (name == key) {
        *index = i;
        return true;
      }
    }
    return false;
  }

 private:
  void Add(const std::string& name, std::size_t index) {
    if (IsNormalized(name)) {
      keys_.emplace_back(name, index);
    } else {
      owned_.push_back(NormalizeFeatureName(name));
      keys_.emplace_back(owned_.back(), index);
    }
  }

  std::vector<std::string> owned_;
  std::vector<std::pair<std::string_view, std::size_t>> keys_;
};

// A term object's members: {"value": x, "weight": w}, each at most once.
struct TermObject {
  std::optional<double> value;   // absent (or null, for a task term)
  std::optional<double> weight;  // absent or null
};

// Reads `{"value": ..., "weight": ...}` (either order, either optional here; the caller checks
// what is required). A state term's "value" must be a number (null is refused by the tree
// decoder); a task term's may be null (absent).
bool ReadTermObject(Scanner& s, bool null_value_is_absent, TermObject* out) {
  if (!s.Consume('{')) return false;
  if (s.Consume('}')) return true;
  bool seen_value = false;
  bool seen_weight = false;
  do {
    std::string_view key;
    if (!s.String(&key) || !s.Consume(':')) return false;
    bool is_value = key == "value";
    if (!is_value && key != "weight") return false;
    bool& seen = is_value ? seen_value : seen_weight;
    if (seen) return false;  // a duplicate key
    seen = true;
    if ((!is_value || null_value_is_absent) && s.Null()) continue;
    Number n;
    if (!s.ParseNumber(&n)) return false;
    (is_value ? out->value : out->weight) = n.AsDouble();
  } while (s.Consume(','));
  return s.Consume('}');
}

// {feature: x | {...}}: the terms keyed by their raw names, each feature at most once (a
// repeated key maps to its feature again, so this also refuses duplicate keys).
template <typename Term, typename Read>
bool ReadTerms(Scanner& s, const FeatureNames& names, std::size_t feature_count,
               std::vector<std::pair<std::string_view, Term>>* terms, Read read_term) {
  if (!s.Consume('{')) return false;
  if (s.Consume('}')) return true;
  // The features seen: bit i of `seen` (with more than 64 features, `seen_more`).
  std::uint64_t seen = 0;
  std::vector<bool> seen_more(feature_count > 64 ? feature_count : 0, false);
  do {
    std::string_view key;
    std::size_t index = 0;
    if (!s.String(&key) || !s.Consume(':') || !names.Find(key, &index)) return false;
    if (feature_count > 64) {
      if (seen_more[index]) return false;
      seen_more[index] = true;
    } else {
      if ((seen >> index) & 1) return false;
      seen |= std::uint64_t{1} << index;
    }
    Term term;
    if (!read_term(index, &term)) return false;
    terms->emplace_back(key, term);
  } while (s.Consume(','));
  if (!s.Consume('}')) return false;
  // The tree decoder iterates an object in ascending key order.
  std::sort(terms->begin(), terms->end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return true;
}

bool ReadState(Scanner& s, const Schema& schema, QueryRequest* q) {
  thread_local FeatureNames names;
  names.Reset(schema.state);
  thread_local std::vector<std::pair<std::string_view, StateTerm>> terms;
  terms.clear();
  bool ok = ReadTerms(s, names, schema.state.size(), &terms,
                      [&](std::size_t index, StateTerm* term) {
    term->feature = index;
    term->weight = schema.state[index].weight;
    if (s.PeekObject()) {
      TermObject object;
      if (!ReadTermObject(s, /*null_value_is_absent=*/false, &object) || !object.value) {
        return false;
      }
      term->value = *object.value;
      if (object.weight) {
        if (*object.weight < 0) return false;
        term->weight = *object.weight;
      }
      return true;
    }
    Number n;
    if (!s.ParseNumber(&n)) return false;
    term->value = n.AsDouble();
    return true;
  });
  if (!ok) return false;
  q->state.reserve(terms.size());
  for (const auto& [key, term] : terms) q->state.push_back(term);
  return true;
}

bool ReadTask(Scanner& s, const Schema& schema, QueryRequest* q) {
  thread_local FeatureNames names;
  names.Reset(schema.performance);
  thread_local std::vector<std::pair<std::string_view, TaskTerm>> terms;
  terms.clear();
  bool ok = ReadTerms(s, names, schema.performance.size(), &terms,
                      [&](std::size_t index, TaskTerm* term) {
    term->feature = index;
    term->weight = 1.0;
    if (s.PeekObject()) {
      TermObject object;
      if (!ReadTermObject(s, /*null_value_is_absent=*/true, &object)) return false;
      term->value = object.value;
      if (object.weight) {
        if (*object.weight < 0) return false;
        term->weight = *object.weight;
      }
    } else {
      Number n;
      if (!s.ParseNumber(&n)) return false;
      term->value = n.AsDouble();
    }
    // An action feature needs a value.
    return term->value.has_value() || schema.performance[index].kind != PerformanceKind::kAction;
  });
  if (!ok) return false;
  q->task.reserve(terms.size());
  for (const auto& [key, term] : terms) q->task.push_back(term);
  return true;
}

bool ReadSetups(Scanner& s, QueryRequest* q) {
  if (!s.Consume('[')) return false;
  if (s.Consume(']')) return false;  // empty setups are refused (422)
  static const std::string kNoField;
  do {
    std::string_view setup;
    if (!s.String(&setup) || q->setups.size() >= kMaxSetups) return false;
    q->setups.emplace_back(setup);
    if (!ValidateSetup(q->setups.back(), kNoField).ok()) return false;
  } while (s.Consume(','));
  return s.Consume(']');
}

bool ReadFraction(Scanner& s, double* out) {
  Number n;
  if (!s.ParseNumber(&n)) return false;
  double x = n.AsDouble();
  if (x < 0 || x > 1) return false;
  *out = x;
  return true;
}

// The body's members, in query_json.cc's CheckKeys order.
enum Member : unsigned {
  kState, kTask, kSetups, kPreferReal, kK, kMinRelativeSimilarity, kMissing, kCriticize,
  kMaxFailureRate, kBallpark, kSeed, kMemberCount
};
constexpr std::string_view kMemberNames[kMemberCount] = {
    "state", "task", "setups", "prefer_real", "k", "min_relative_similarity",
    "missing", "criticize", "max_failure_rate", "ballpark", "seed"};

bool ReadMember(Scanner& s, unsigned member, const Schema& schema, QueryRequest* q) {
  // A null member is absent (OptionalMember).
  if (s.Null()) return true;
  switch (member) {
    case kState: return ReadState(s, schema, q);
    case kTask: return ReadTask(s, schema, q);
    case kSetups: return ReadSetups(s, q);
    case kPreferReal: return s.Bool(&q->prefer_real);
    case kCriticize: return s.Bool(&q->criticize);
    case kK: {
      Number n;
      std::int64_t k = 0;
      if (!s.ParseNumber(&n) ||
          !ToInteger(n, std::numeric_limits<std::int64_t>::min(),
                     std::numeric_limits<std::int64_t>::max(), &k) ||
          k < 1 || k > kMaxK) {
        return false;
      }
      q->k = static_cast<int>(k);
      return true;
    }
    case kMinRelativeSimilarity: return ReadFraction(s, &q->min_relative_similarity);
    case kMaxFailureRate: return ReadFraction(s, &q->max_failure_rate);
    case kMissing: {
      std::string_view text;
      if (!s.String(&text)) return false;
      if (text == "safe") {
        q->missing = MissingPolicy::kSafe;
      } else if (text == "curious") {
        q->missing = MissingPolicy::kCurious;
      } else {
        return false;
      }
      return true;
    }
    case kBallpark: {
      std::string_view text;
      if (!s.String(&text)) return false;
      for (auto m : {BallparkMethod::kBest, BallparkMethod::kRandom, BallparkMethod::kWeighted,
                     BallparkMethod::kAverage}) {
        if (text == BallparkMethodName(m)) {
          q->ballpark = m;
          return true;
        }
      }
      return false;
    }
    case kSeed: {
      Number n;
      std::int64_t seed = 0;
      if (!s.ParseNumber(&n) ||
          !ToInteger(n, 0, std::numeric_limits<std::int64_t>::max(), &seed)) {
        return false;
      }
      q->seed = static_cast<std::uint64_t>(seed);
      return true;
    }
    default: return false;
  }
}

}  // namespace

std::optional<QueryRequest> ScanQuery(std::string_view json, const Schema& schema) {
  Scanner s(json);
  if (!s.Consume('{')) return std::nullopt;
  QueryRequest q;
  if (!s.Consume('}')) {
    unsigned seen = 0;
    do {
      std::string_view key;
      if (!s.String(&key) || !s.Consume(':')) return std::nullopt;
      unsigned member = kMemberCount;
      for (unsigned m = 0; m < kMemberCount; ++m) {
        if (key == kMemberNames[m]) member = m;
      }
      if (member == kMemberCount || (seen & (1u << member)) != 0) return std::nullopt;
      seen |= 1u << member;
      if (!ReadMember(s, member, schema, &q)) return std::nullopt;
    } while (s.Consume(','));
    if (!s.Consume('}')) return std::nullopt;
  }
  if (!s.AtEnd()) return std::nullopt;
  return q;
}

}  // namespace bblib::protocol
