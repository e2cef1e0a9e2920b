// libFuzzer target: POST .../query bodies (protocol/query_json.h DecodeQuery) against the
// reference hexapod schema. Invariants: a refusal is an error with a message; an accepted query
// encodes (every field explicit) to text that decodes to a query with the same encoding; and
// DecodeQuery's one-pass scanner agrees with the tree decoder (protocol/query_json_scan.h):
// what it accepts the tree accepts with the same encoding, and every refusal is the tree's.
#include <cstddef>
#include <cstdint>

#include "core/schema.h"
#include "protocol/query_json.h"
#include "protocol/query_json_scan.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  static const Schema schema = ReferenceHexapodSchema();
  const std::string_view text = fuzz::AsText(data, size);
  Result<QueryRequest> decoded = DecodeQuery(text, schema);
  Result<QueryRequest> tree = protocol::DecodeQueryTree(text, schema);
  std::optional<QueryRequest> scanned = protocol::ScanQuery(text, schema);
  FUZZ_CHECK(decoded.ok() == tree.ok());
  FUZZ_CHECK(!scanned || tree.ok());
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    FUZZ_CHECK(decoded.status().code() == tree.status().code());
    FUZZ_CHECK(decoded.status().message() == tree.status().message());
    FUZZ_CHECK(decoded.status().details() == tree.status().details());
    return 0;
  }
  std::string once = EncodeQuery(*decoded, schema);
  fuzz::CheckSameText(once, EncodeQuery(*tree, schema));
  if (scanned) fuzz::CheckSameText(once, EncodeQuery(*scanned, schema));
  Result<QueryRequest> again = DecodeQuery(once, schema);
  fuzz::CheckReDecodes(again.status(), once);
  fuzz::CheckSameText(once, EncodeQuery(*again, schema));
  return 0;
}
