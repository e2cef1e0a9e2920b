// The ingest fast path of DecodeExperiencesJson (json_codec.h): plain experience bodies decoded
// straight from the text, without building a JSON tree.
//
// It only ever accepts: the body is what the tree decoder reads without any error, and the
// experiences are exactly the tree decoder's (same strings, the same double for every number,
// also -0 and integers, which nlohmann reads as int64 and converts). Anything else (escapes or
// non-ASCII in strings, an inline configuration, a number outside the plain grammar or with
// more than 18 digits or out of range, unknown or repeated keys, a wrong type, a failed
// validation, ...) answers "not mine" and the caller decodes the text with the tree decoder,
// which also produces every error. tests/protocol/experience_fast_decode_test.cc compares both
// on random and mutated bodies.
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/json_codec.h"

namespace bblib {
namespace {

class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  void SkipSpace() {
    while (at_ < text_.size()) {
      char c = text_[at_];
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
      ++at_;
    }
  }
  bool Consume(char c) {
    SkipSpace();
    if (at_ < text_.size() && text_[at_] == c) {
      ++at_;
      return true;
    }
    return false;
  }
  bool Peek(char c) {
    SkipSpace();
    return at_ < text_.size() && text_[at_] == c;
  }
  bool AtEnd() {
    SkipSpace();
    return at_ == text_.size();
  }
  // A string of printable ASCII without escapes (anything else: not mine).
  bool String(std::string_view* out) {
    if (!Consume('"')) return false;
    std::size_t start = at_;
    while (at_ < text_.size()) {
      auto c = static_cast<unsigned char>(text_[at_]);
      if (c == '"') {
        *out = text_.substr(start, at_ - start);
        ++at_;
        return true;
      }
      if (c < 0x20 || c >= 0x7f || c == '\\') return false;
      ++at_;
    }
    return false;
  }
  // A number in JSON's grammar, read as nlohmann::json reads it and converted to double.
  bool Number(double* out) {
    SkipSpace();
    const std::size_t start = at_;
    auto digit = [&](std::size_t i) { return i < text_.size() && text_[i] >= '0' && text_[i] <= '9'; };
    std::size_t i = at_;
    if (i < text_.size() && text_[i] == '-') ++i;
    if (!digit(i)) return false;
    if (text_[i] == '0') {
      ++i;
    } else {
      while (digit(i)) ++i;
    }
    bool integer = true;
    if (i < text_.size() && text_[i] == '.') {
      integer = false;
      ++i;
      if (!digit(i)) return false;
      while (digit(i)) ++i;
    }
    if (i < text_.size() && (text_[i] == 'e' || text_[i] == 'E')) {
      integer = false;
      ++i;
      if (i < text_.size() && (text_[i] == '+' || text_[i] == '-')) ++i;
      if (!digit(i)) return false;
      while (digit(i)) ++i;
    }
    const char* first = text_.data() + start;
    const char* last = text_.data() + i;
    if (integer) {
      // nlohmann: an int64 (or uint64), then get<double>() converts it; -0 is the integer 0.
      if (last - first > 18) return false;
      std::int64_t value = 0;
      auto [end, error] = std::from_chars(first, last, value);
      if (error != std::errc() || end != last) return false;
      *out = static_cast<double>(value);
    } else {
      // nlohmann: strtod, correctly rounded like from_chars; out of range is not mine.
      auto [end, error] = std::from_chars(first, last, *out);
      if (error != std::errc() || end != last) return false;
    }
    at_ = i;
    return true;
  }
  // An object's members: `member(key)` reads each value; false stops (not mine).
  template <typename F>
  bool Members(F member) {
    if (!Consume('{')) return false;
    if (Consume('}')) return true;
    do {
      std::string_view key;
      if (!String(&key) || !Consume(':') || !member(key)) return false;
    } while (Consume(','));
    return Consume('}');
  }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
};

// The feature named exactly `key`, else Schema's lookup by normalized name and alias (as the
// tree decoder does).
template <typename Feature, typename Find>
int FindFeature(const std::vector<Feature>& features, std::string_view key, Find find) {
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (features[i].name == key) return static_cast<int>(i);
  }
  return find(key);
}

bool State(Scanner& s, const Schema& schema, std::vector<double>* out) {
  out->assign(schema.state.size(), kAbsent);
  std::vector<bool> seen(schema.state.size(), false);
  return s.Members([&](std::string_view key) {
    int index = FindFeature(schema.state, key, [&](std::string_view k) { return schema.FindState(k); });
    if (index < 0) return false;
    auto i = static_cast<std::size_t>(index);
    if (seen[i]) return false;
    seen[i] = true;
    if (s.Peek('{')) {  // {"value": x}
      std::string_view inner;
      return s.Consume('{') && s.String(&inner) && inner == "value" && s.Consume(':') &&
             s.Number(&(*out)[i]) && s.Consume('}');
    }
    return s.Number(&(*out)[i]);
  });
}

bool Performance(Scanner& s, const Schema& schema, std::vector<PerformanceValue>* out) {
  out->assign(schema.performance.size(), PerformanceValue{});
  std::vector<bool> seen(schema.performance.size(), false);
  return s.Members([&](std::string_view key) {
    int index = FindFeature(schema.performance, key,
                            [&](std::string_view k) { return schema.FindPerformance(k); });
    if (index < 0) return false;
    auto i = static_cast<std::size_t>(index);
    if (seen[i]) return false;
    seen[i] = true;
    PerformanceValue& value = (*out)[i];
    if (!s.Peek('{')) {
      value.std = 0;  // a plain number is {"mean": x, "std": 0}
      return s.Number(&value.mean);
    }
    bool has_mean = false, has_std = false;
    bool read = s.Members([&](std::string_view name) {
      if (name == "mean" && !has_mean) {
        has_mean = true;
        return s.Number(&value.mean);
      }
      if (name == "std" && !has_std) {
        has_std = true;
        return s.Number(&value.std);
      }
      return false;
    });
    return read && has_mean;
  });
}

// One experience object in the request form.
bool Experience1(Scanner& s, const Schema& schema, ExperienceBody* out) {
  Experience& e = out->experience;
  enum : unsigned { kId = 1, kConfiguration = 2, kSetup = 4, kSource = 8, kOutcome = 16,
                    kState = 32, kPerformance = 64 };
  unsigned seen = 0;
  auto once = [&seen](unsigned bit) {
    if ((seen & bit) != 0) return false;
    seen |= bit;
    return true;
  };
  auto text = [&s](std::string* into) {
    std::string_view value;
    if (!s.String(&value)) return false;
    into->assign(value);
    return true;
  };
  bool read = s.Members([&](std::string_view key) {
    if (key == "experience_id") return once(kId) && text(&e.experience_id);
    if (key == "configuration") return once(kConfiguration) && text(&e.configuration);
    if (key == "setup") return once(kSetup) && text(&e.setup);
    if (key == "source") return once(kSource) && text(&e.source);
    if (key == "outcome") {
      std::string outcome;
      if (!once(kOutcome) || !text(&outcome)) return false;
      if (outcome != "ok" && outcome != "failure") return false;
      e.outcome = outcome == "ok" ? Outcome::kOk : Outcome::kFailure;
      return true;
    }
    if (key == "state") return once(kState) && State(s, schema, &e.state);
    if (key == "performance") return once(kPerformance) && Performance(s, schema, &e.performance);
    return false;
  });
  const unsigned required = kId | kConfiguration | kSetup | kState | kPerformance;
  if (!read || (seen & required) != required) return false;
  if (!(seen & kOutcome)) e.outcome = Outcome::kOk;
  return e.Validate(schema, /*require_complete=*/true).ok();
}

}  // namespace

std::optional<ExperienceBatch> DecodeExperiencesFast(std::string_view text, const Schema& schema) {
  Scanner s(text);
  ExperienceBatch out;
  s.SkipSpace();
  // {"experiences": [...]} (only that key) or one experience.
  Scanner probe = s;
  std::string_view first;
  if (probe.Consume('{') && probe.String(&first) && first == "experiences") {
    out.batch = true;
    if (!s.Consume('{') || !s.String(&first) || !s.Consume(':') || !s.Consume('[')) {
      return std::nullopt;
    }
    do {
      if (out.items.size() >= kMaxExperienceBatch) return std::nullopt;
      out.items.emplace_back();
      if (!Experience1(s, schema, &out.items.back())) return std::nullopt;
    } while (s.Consume(','));
    if (!s.Consume(']') || !s.Consume('}')) return std::nullopt;
  } else {
    out.items.emplace_back();
    if (!Experience1(s, schema, &out.items.back())) return std::nullopt;
  }
  if (!s.AtEnd()) return std::nullopt;
  return out;
}

}  // namespace bblib
