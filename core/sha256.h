// SHA-256 (FIPS 180-4), used for content addresses. Pure function, thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace bblib {

std::array<std::uint8_t, 32> Sha256(std::string_view data);
// Lower-case hex of the digest (64 characters).
std::string Sha256Hex(std::string_view data);

}  // namespace bblib
