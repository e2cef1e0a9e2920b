// libFuzzer target: POST /v1/casebases bodies (protocol/json_codec.h DecodeSchemaJson).
// Invariants: a refusal is an error with a message; an accepted schema is valid and decodes
// back from its encoding to an equal Schema (bit-exact numbers) with the same encoding.
#include <cstddef>
#include <cstdint>

#include "protocol/json_codec.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  Result<Schema> decoded = DecodeSchemaJson(fuzz::AsText(data, size));
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  FUZZ_CHECK(decoded->Validate().ok());
  std::string once = EncodeSchemaJson(*decoded);
  Result<Schema> again = DecodeSchemaJson(once);
  fuzz::CheckReDecodes(again.status(), once);
  FUZZ_CHECK(*again == *decoded);
  fuzz::CheckSameText(once, EncodeSchemaJson(*again));
  return 0;
}
