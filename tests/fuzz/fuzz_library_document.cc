// libFuzzer target: library documents (protocol/library_document.h DecodeLibraryDocument) in
// JSON and YAML, as POST .../import and `bblib import` read them. Invariants: a refusal is an
// error with a message; an accepted document re-encodes in both formats to text that decodes
// to the same content (same bytes when encoded again), and the two formats agree.
#include <cstddef>
#include <cstdint>

#include "protocol/library_document.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib;
  Result<LibraryContent> decoded = DecodeLibraryDocument(fuzz::AsText(data, size), "fuzz.yml");
  if (!decoded.ok()) {
    fuzz::CheckRefusal(decoded.status());
    return 0;
  }
  std::string canonical;
  for (DocumentFormat format : {DocumentFormat::kJson, DocumentFormat::kYaml}) {
    std::string once = EncodeLibraryDocument(*decoded, format);
    Result<LibraryContent> again = DecodeLibraryDocument(once, "re-encoded");
    fuzz::CheckReDecodes(again.status(), once);
    fuzz::CheckSameText(once, EncodeLibraryDocument(*again, format));
    // Both formats carry the same content: compare through the JSON encoding.
    std::string json = EncodeLibraryDocument(*again, DocumentFormat::kJson);
    if (canonical.empty()) canonical = json;
    fuzz::CheckSameText(canonical, json);
  }
  return 0;
}
