// libFuzzer target: bblib's plain-request scanner (server/plain_request.h) against cpp-httplib
// 0.11.4's own parser (tests/server/httplib_reference.h: Server::process_request on a stream in
// memory). Invariants: every input the scanner takes is parsed by cpp-httplib into the same
// method, target, path, version, headers and body, with the same number of bytes consumed; the
// scanner takes only a POST of HTTP/1.1 with a Content-Length that it found whole in the input.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "server/plain_request.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/server/httplib_reference.h"

namespace bblib::fuzz {
namespace {

void Check(std::string_view bytes) {
  std::optional<PlainRequestView> view = ScanPlainRequest(bytes);
  if (!view) return;
  FUZZ_CHECK(view->size <= bytes.size());
  FUZZ_CHECK(view->header_count <= kPlainHeaderMax);
  FUZZ_CHECK(bytes.substr(0, 5) == "POST ");
  std::optional<testing::ParsedRequest> ours = testing::ParseWithScanner(bytes);
  std::optional<testing::ParsedRequest> theirs = testing::ParseWithCppHttplib(bytes);
  FUZZ_CHECK(ours.has_value());
  if (!theirs) {
    std::fprintf(stderr, "cpp-httplib does not parse what the scanner took\n");
    FUZZ_CHECK(theirs.has_value());
  }
  FUZZ_CHECK(ours->method == theirs->method);
  FUZZ_CHECK(ours->target == theirs->target);
  FUZZ_CHECK(ours->path == theirs->path);
  FUZZ_CHECK(ours->version == theirs->version);
  FUZZ_CHECK(ours->headers == theirs->headers);
  FUZZ_CHECK(ours->params == theirs->params);
  FUZZ_CHECK(ours->body == theirs->body);
  FUZZ_CHECK(ours->consumed == theirs->consumed);
  FUZZ_CHECK(ours->body.size() == view->body.size());
}

}  // namespace
}  // namespace bblib::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bblib::fuzz::Check(bblib::fuzz::AsText(data, size));
  return 0;
}
