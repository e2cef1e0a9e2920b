// libFuzzer target: bblib's plain-request scanner (server/plain_request.h) against cpp-httplib
// 0.11.4's own parser (tests/server/httplib_reference.h: Server::process_request on a stream in
// memory). Invariants: every input the scanner takes (its body completed when it is cut off) is
// parsed by cpp-httplib into the same method, target, path, version, headers, params and body,
// with the same number of bytes consumed; the scanner takes only a POST, and only header
// sections that HeaderSectionCheck (server/header_check.h) finds no fault in.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "server/header_check.h"
#include "server/plain_request.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/server/httplib_reference.h"

namespace bblib::fuzz {
namespace {

void Check(std::string_view input) {
  std::optional<PlainRequestView> view = ScanPlainRequest(input);
  if (!view) return;
  FUZZ_CHECK(view->head_size + view->body.size() <= input.size());
  FUZZ_CHECK(view->body.size() <= view->content_length);
  // What the scanner takes is well-formed to the connection's check of cpp-httplib's reads.
  HeaderSectionCheck check;
  check.Feed(input.data(), view->head_size);
  FUZZ_CHECK(check.fault() == nullptr);
  // The rest of a body that is not all here, as a client would send it.
  if (view->content_length > (1u << 16)) return;  // the parsers read bodies alike; keep it fast
  std::string bytes(input);
  if (!view->complete()) {
    bytes.append(view->content_length - view->body.size(), 'x');
    view = ScanPlainRequest(bytes);
    FUZZ_CHECK(view.has_value() && view->complete());
  }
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
