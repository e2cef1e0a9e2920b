// Checks shared by the fuzz targets: an invariant that fails prints what broke and aborts, which
// libFuzzer reports as a crash and saves the input. Used only by tests/fuzz/.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/status.h"

// Aborts with the condition's text when `cond` is false.
#define FUZZ_CHECK(cond)                                                                 \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

namespace bblib::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A refused input: the Status is an error with a message a client can read.
// BBLIB_FUZZ_VERBOSE=1 prints each refusal (to see what a seed input is refused for).
inline void CheckRefusal(const Status& status) {
  FUZZ_CHECK(!status.ok());
  FUZZ_CHECK(!status.message().empty());
  static const bool verbose = std::getenv("BBLIB_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", status.ToString().c_str());
}

// A re-encoded value must decode: prints the status and the text when it does not.
inline void CheckReDecodes(const Status& status, const std::string& text) {
  if (!status.ok()) {
    std::fprintf(stderr, "re-encoded value does not decode: %s\n%s\n", status.ToString().c_str(),
                 text.c_str());
    std::abort();
  }
}

// Two encodings that must be equal: prints both when they differ.
inline void CheckSameText(const std::string& a, const std::string& b) {
  if (a != b) {
    std::fprintf(stderr, "encodings differ:\n--- first\n%s\n--- second\n%s\n", a.c_str(),
                 b.c_str());
    std::abort();
  }
}

}  // namespace bblib::fuzz
