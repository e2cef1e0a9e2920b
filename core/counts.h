// Sizes of a case base in a library. Plain value.
#pragma once

#include <cstdint>

namespace bblib {

struct Counts {
  std::int64_t behaviors = 0;
  std::int64_t configurations = 0;
  std::int64_t contexts = 0;
  std::int64_t evaluations = 0;
  std::int64_t experiences = 0;
  std::int64_t aggregates = 0;
  std::int64_t failures = 0;  // sum of the evaluations' failures
};

}  // namespace bblib
