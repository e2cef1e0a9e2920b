// libFuzzer target: POST .../configurations bodies (protocol/json_codec.h
// DecodeConfigurationJson). Invariants: a refusal is an error with a message; an accepted
// configuration is valid and re-encodes to text that decodes to the same encoding.
#include <cstddef>
#include <cstdint>

#include "protocol/json_codec.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  Result<ConfigurationSpec> decoded = DecodeConfigurationJson(fuzz::AsText(data, size));
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  FUZZ_CHECK(decoded->Validate().ok());
  std::string once = EncodeConfigurationJson(*decoded);
  Result<ConfigurationSpec> again = DecodeConfigurationJson(once);
  fuzz::CheckReDecodes(again.status(), once);
  fuzz::CheckSameText(once, EncodeConfigurationJson(*again));
  return 0;
}
