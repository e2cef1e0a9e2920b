// Canonical text forms used for content addresses: shortest round-trip numbers and JSON string
// escaping, written without any JSON library (core depends on the standard library only).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace bblib {

// Shortest decimal form that reads back as the same double ("50", "0.51", "1e-05"); -0 is "0".
// Requires a finite value.
std::string FormatNumber(double value);
// FormatNumber(value) appended to `out` (no temporary string).
void AppendNumber(std::string& out, double value);

// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or code points above
// U+10FFFF); otherwise false with the offset of the first bad byte in `*bad_offset`.
bool IsValidUtf8(std::string_view text, std::size_t* bad_offset = nullptr);

// `text` as a JSON string literal, with quotes.
std::string JsonQuote(std::string_view text);
// JsonQuote(text) appended to `out` (no temporary string).
void AppendJsonQuote(std::string& out, std::string_view text);

}  // namespace bblib
