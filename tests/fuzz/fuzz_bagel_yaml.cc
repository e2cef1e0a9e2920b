// libFuzzer target: Bagel behavior graphs in YAML, either dialect (protocol/bagel_yaml.h
// ParseBagelGraph). Invariants: a refusal is an error with a message; an accepted graph is
// valid and its name-keyed emission parses back to an equal Graph.
#include <cstddef>
#include <cstdint>

#include "protocol/bagel_yaml.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  Result<Graph> decoded = ParseBagelGraph(fuzz::AsText(data, size), "fuzz.yml");
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  FUZZ_CHECK(decoded->Validate().ok());
  std::string once = EmitBagelGraph(*decoded);
  Result<Graph> again = ParseBagelGraph(once, "emitted.yml");
  fuzz::CheckReDecodes(again.status(), once);
  FUZZ_CHECK(*again == *decoded);
  fuzz::CheckSameText(once, EmitBagelGraph(*again));
  return 0;
}
