// libFuzzer target: POST .../query bodies (protocol/query_json.h DecodeQuery) against the
// reference hexapod schema. Invariants: a refusal is an error with a message; an accepted query
// encodes (every field explicit) to text that decodes to a query with the same encoding.
#include <cstddef>
#include <cstdint>

#include "core/schema.h"
#include "protocol/query_json.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  static const Schema schema = ReferenceHexapodSchema();
  Result<QueryRequest> decoded = DecodeQuery(fuzz::AsText(data, size), schema);
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  std::string once = EncodeQuery(*decoded, schema);
  Result<QueryRequest> again = DecodeQuery(once, schema);
  fuzz::CheckReDecodes(again.status(), once);
  fuzz::CheckSameText(once, EncodeQuery(*again, schema));
  return 0;
}
