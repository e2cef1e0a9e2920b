#include "protocol/json_writer.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/canonical.h"

namespace bblib::protocol {

void AppendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  // The text is made in `text` and appended once.
  char text[48];
  char* p = text;
  if (std::signbit(value)) *p++ = '-';
  value = std::fabs(value);
  if (value == 0) {
    *p++ = '0';
    *p++ = '.';
    *p++ = '0';
    out.append(text, p);
    return;
  }
  if (value < 1e15 && value == std::floor(value)) {
    // An integral value below 1e15 (below 2^53, so exact, and no other decimal of at most 15
    // digits is within half an ulp of it): its shortest digits are the integer's without the
    // trailing zeros, and the first layout below puts those zeros back: the integer, ".0".
    auto [end, error] = std::to_chars(p, text + sizeof(text), static_cast<std::uint64_t>(value));
    (void)error;  // 48 characters hold any integer below 1e15
    end[0] = '.';
    end[1] = '0';
    out.append(text, end + 2);
    return;
  }
  if (value >= 1e-4 && value < 1e7) {
    // A decimal of at most eight places (0.12, 3.1, 0.00390625), the common non-integral
    // value of answers: with m = round(value 10^8) less its trailing zeros, m / 10^d (d <= 8
    // places) is correctly rounded (m and 10^d are exact doubles below 2^53), so when it equals
    // `value` the decimal reads back as `value`. No other decimal of at most 15 significant
    // digits does (two of them are never the same double: DBL_DIG is 15), so its digits are the
    // shortest round-trip digits below, and the layout is the second or third one there:
    // fixed, d places. (For such a decimal value 10^8 is within 0.25 of m: m < 10^15.)
    static constexpr double kPowers[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
    static constexpr std::uint64_t kIntPowers[] = {1, 10, 100, 1000, 10000, 100000, 1000000,
                                                   10000000, 100000000};
    auto m = static_cast<std::uint64_t>(std::llround(value * 1e8));
    int d = 8;
    while (d > 0 && m % 10 == 0) {
      m /= 10;
      --d;
    }
    if (d > 0 && static_cast<double>(m) / kPowers[d] == value) {
      std::uint64_t fraction = m % kIntPowers[d];
      auto [end, error] = std::to_chars(p, text + sizeof(text), m / kIntPowers[d]);
      (void)error;  // below 10^7
      *end = '.';
      for (int i = d; i > 0; --i) {
        end[i] = static_cast<char>('0' + fraction % 10);
        fraction /= 10;
      }
      out.append(text, end + 1 + d);
      return;
    }
  }
  if (value >= 1e-4 && value < 1e15) {
    // Not integral (taken above), so the layout below is the second or third: the shortest
    // digits in fixed notation. to_chars without a format writes the shortest digits in fixed
    // notation where that is not longer than the scientific one (C++ [charconv.to.chars]),
    // which in this range is always so from 1e-3 on (k digits: at most k + 4 characters
    // against at least k + 4) and below 1e-3 but for one significant digit ("2e-04", a decimal
    // of four places, taken above). Whatever it writes in scientific notation goes on below.
    auto [end, error] = std::to_chars(p, text + sizeof(text), value);
    if (error == std::errc() && std::memchr(p, 'e', static_cast<std::size_t>(end - p)) == nullptr) {
      out.append(text, end);
      return;
    }
  }
  // Shortest round-trip digits d1.d2...dk e E, then nlohmann::json's layout (its
  // dtoa_impl::format_buffer with min_exp -4 and max_exp 15): with n = E + 1 the position of
  // the decimal point after the first digit,
  //   k <= n <= 15:  digits, n - k zeros, ".0"      (1234.0, 1e+16 is past this)
  //   0 < n <= 15:   digits with a point after n    (12.34)
  //   -4 < n <= 0:   "0." -n zeros, digits          (0.0012)
  //   otherwise:     d[.digits]e+XX                 (1e-05, 1.5e+20)
  char buffer[40];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                    std::chars_format::scientific);
  if (error != std::errc()) {
    out += "null";  // unreachable: 40 characters hold any double
    return;
  }
  // "d.ddde+XX" or "de-XX": the digits without the point, and the exponent.
  char digits[24];
  int k = 0;
  const char* q = buffer;
  for (; q < end && *q != 'e'; ++q) {
    if (*q != '.') digits[k++] = *q;
  }
  int exponent = 0;
  const bool negative = q + 1 < end && q[1] == '-';
  for (const char* e = q + 2; e < end; ++e) exponent = exponent * 10 + (*e - '0');
  if (negative) exponent = -exponent;
  const int n = exponent + 1;
  auto copy = [&p, &digits](int from, int to) {
    for (int i = from; i < to; ++i) *p++ = digits[i];
  };
  if (k <= n && n <= 15) {
    copy(0, k);
    for (int i = k; i < n; ++i) *p++ = '0';
    *p++ = '.';
    *p++ = '0';
  } else if (0 < n && n <= 15) {
    copy(0, n);
    *p++ = '.';
    copy(n, k);
  } else if (-4 < n && n <= 0) {
    *p++ = '0';
    *p++ = '.';
    for (int i = 0; i < -n; ++i) *p++ = '0';
    copy(0, k);
  } else {
    *p++ = digits[0];
    if (k > 1) {
      *p++ = '.';
      copy(1, k);
    }
    // The exponent as nlohmann writes it: a sign and at least two digits.
    const int shown = n - 1;
    *p++ = 'e';
    *p++ = shown < 0 ? '-' : '+';
    const int magnitude = std::abs(shown);
    if (magnitude < 10) *p++ = '0';
    auto [exponent_end, exponent_error] = std::to_chars(p, text + sizeof(text), magnitude);
    (void)exponent_error;  // room for any double's exponent (at most 1 + 17 + 1 + 6 so far)
    p = exponent_end;
  }
  out.append(text, p);
}

void AppendJsonString(std::string& out, std::string_view text) {
  // Most keys and names are printable ASCII: copied as they are, in one pass.
  std::size_t plain = 0;
  while (plain < text.size()) {
    const auto c = static_cast<unsigned char>(text[plain]);
    if (c < 0x20 || c >= 0x80 || c == '"' || c == '\\') break;
    ++plain;
  }
  if (plain == text.size()) {
    out.push_back('"');
    out.append(text);
    out.push_back('"');
    return;
  }
  const bool valid = IsValidUtf8(text, nullptr);
  out.push_back('"');
  std::size_t i = 0;
  while (i < text.size()) {
    // Bytes that need no escape are copied as one run.
    std::size_t run = i;
    while (run < text.size()) {
      const auto c = static_cast<unsigned char>(text[run]);
      if (c == '"' || c == '\\' || c < 0x20 || (c >= 0x80 && !valid)) break;
      ++run;
    }
    if (run > i) {
      out.append(text.data() + i, run - i);
      i = run;
      continue;
    }
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte >= 0x80 && !valid) {
      // A valid sequence is copied, anything else becomes U+FFFD one byte at a time.
      std::size_t length = byte >= 0xf0 ? 4 : byte >= 0xe0 ? 3 : byte >= 0xc0 ? 2 : 1;
      if (length > 1 && i + length <= text.size() && IsValidUtf8(text.substr(i, length), nullptr)) {
        out.append(text.substr(i, length));
        i += length;
      } else {
        out += "\xef\xbf\xbd";
        ++i;
      }
      continue;
    }
    switch (byte) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (byte < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x", byte);
          out += escaped;
        } else {
          out.push_back(static_cast<char>(byte));
        }
    }
    ++i;
  }
  out.push_back('"');
}

void JsonWriter::Separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) out_.push_back(',');
    first_.back() = false;
  }
}

JsonWriter& JsonWriter::BeginObject() {
  Separate();
  out_.push_back('{');
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  out_.push_back('}');
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  Separate();
  out_.push_back('[');
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  out_.push_back(']');
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  Separate();
  AppendJsonString(out_, key);
  out_.push_back(':');
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::Value(double value) {
  Separate();
  AppendJsonNumber(out_, value);
  return *this;
}

JsonWriter& JsonWriter::Int(std::int64_t value) {
  Separate();
  char text[24];
  auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  (void)error;  // 24 characters hold any int64
  out_.append(text, end);
  return *this;
}

JsonWriter& JsonWriter::String(std::string_view value) {
  Separate();
  AppendJsonString(out_, value);
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  Separate();
  out_ += value ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Null() {
  Separate();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::Raw(std::string_view json) {
  Separate();
  out_.append(json);
  return *this;
}

}  // namespace bblib::protocol
