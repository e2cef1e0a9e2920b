// Canonical text forms used for content addresses: shortest round-trip numbers and JSON string
// escaping, written without any JSON library (core depends on the standard library only).
#pragma once

#include <string>
#include <string_view>

namespace bblib {

// Shortest decimal form that reads back as the same double ("50", "0.51", "1e-05"); -0 is "0".
// Requires a finite value.
std::string FormatNumber(double value);

// `text` as a JSON string literal, with quotes.
std::string JsonQuote(std::string_view text);

}  // namespace bblib
