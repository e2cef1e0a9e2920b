// libFuzzer target: POST .../behaviors bodies (protocol/json_codec.h DecodeBehaviorJson).
// Invariants: a refusal is an error with a message; an accepted behavior is valid, and its
// encoding (with "hash") decodes to a behavior with the same encoding and the same hash.
#include <cstddef>
#include <cstdint>

#include "protocol/json_codec.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  Result<Behavior> decoded = DecodeBehaviorJson(fuzz::AsText(data, size));
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  FUZZ_CHECK(decoded->Validate().ok());
  std::string once = EncodeBehaviorJson(*decoded);
  Result<Behavior> again = DecodeBehaviorJson(once);
  fuzz::CheckReDecodes(again.status(), once);
  fuzz::CheckSameText(once, EncodeBehaviorJson(*again));
  FUZZ_CHECK(again->Hash() == decoded->Hash());
  return 0;
}
