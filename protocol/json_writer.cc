#include "protocol/json_writer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/canonical.h"

namespace bblib::protocol {
namespace {

void AppendExponent(std::string& out, int exponent) {
  out.push_back('e');
  out.push_back(exponent < 0 ? '-' : '+');
  const int magnitude = std::abs(exponent);
  if (magnitude < 10) out.push_back('0');
  char text[8];
  auto [end, error] = std::to_chars(text, text + sizeof(text), magnitude);
  (void)error;  // 8 characters hold any double's exponent
  out.append(text, end);
}

}  // namespace

void AppendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  if (std::signbit(value)) out.push_back('-');
  value = std::fabs(value);
  if (value == 0) {
    out += "0.0";
    return;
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
  char digit_buffer[24];
  int k = 0;
  const char* p = buffer;
  for (; p < end && *p != 'e'; ++p) {
    if (*p != '.') digit_buffer[k++] = *p;
  }
  int exponent = 0;
  const bool negative = p + 1 < end && p[1] == '-';
  for (const char* q = p + 2; q < end; ++q) exponent = exponent * 10 + (*q - '0');
  if (negative) exponent = -exponent;
  const std::string_view digits(digit_buffer, static_cast<std::size_t>(k));
  const int n = exponent + 1;
  if (k <= n && n <= 15) {
    out += digits;
    out.append(static_cast<std::size_t>(n - k), '0');
    out += ".0";
  } else if (0 < n && n <= 15) {
    out.append(digits.substr(0, static_cast<std::size_t>(n)));
    out.push_back('.');
    out.append(digits.substr(static_cast<std::size_t>(n)));
  } else if (-4 < n && n <= 0) {
    out += "0.";
    out.append(static_cast<std::size_t>(-n), '0');
    out += digits;
  } else {
    out.push_back(digits[0]);
    if (k > 1) {
      out.push_back('.');
      out.append(digits.substr(1));
    }
    AppendExponent(out, n - 1);
  }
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
