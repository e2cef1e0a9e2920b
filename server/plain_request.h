// Plain requests read by bblib's connection loop without cpp-httplib's parser (docs/server.md,
// "Plain requests"). cpp-httplib 0.11.4 reads a request line and its headers a byte at a time
// through Stream::read, matches the request line with a std::regex, URL-decodes every header
// value, and adds four headers of its own (REMOTE_ADDR, ...): about 5 us of an ingest request's
// 110 us. The hot requests (robots posting experiences, controllers posting queries) are small
// and plain, so the loop reads those itself, when all of the request is in its buffer already.
//
// ScanPlainRequest takes only the plainest form, byte for byte, and anything else is left to
// cpp-httplib with nothing consumed:
// - the request line "POST <path> HTTP/1.1", the path of [A-Za-z0-9/_.-] only (no '%', no
//   query), at most kPlainPathMax bytes;
// - header lines "Name: value" (one space after the colon, the value of printable ASCII
//   without '%', not empty, no white space at its start or end), each name at most once and
//   from this list (any case; so at most kPlainHeaderMax lines): Host, Content-Type, Content-Length (digits, at
//   most 9), Authorization, Connection ("close" or "keep-alive"), User-Agent, Accept, and
//   Accept-Encoding when it names neither gzip nor br (cpp-httplib would compress the answer);
//   a Content-Type of a form (multipart/form-data, application/x-www-form-urlencoded: cpp-httplib
//   parses such bodies) is not taken;
// - Content-Length present, and the body whole in `bytes`.
// Not taken, so cpp-httplib decides as before: Transfer-Encoding, Content-Encoding, Expect,
// Range, HTTP/1.0, obsolete line folding, bare LF, tabs, control or non-ASCII bytes, duplicates.
//
// For what it takes, FillPlainRequest gives the httplib::Request that cpp-httplib would have
// given the handlers (method, target, path, version, the headers as sent, the body), without
// the REMOTE_ADDR, REMOTE_PORT, LOCAL_ADDR and LOCAL_PORT headers (bblib reads the Request's
// fields of the same name, which the connection loop sets): the fuzz
// target fuzz_plain_request compares the two parsers on every input the scanner takes.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace httplib {
struct Request;
}

namespace bblib {

inline constexpr std::size_t kPlainHeaderMax = 8;  // the names it knows
inline constexpr std::size_t kPlainPathMax = 1024;

struct PlainRequestView {
  std::string_view path;
  struct Header {
    std::string_view name, value;
  };
  std::array<Header, kPlainHeaderMax> headers;
  std::size_t header_count = 0;
  std::string_view body;
  bool close = false;  // "Connection: close"
  std::size_t size = 0;  // the request's bytes in the input (request line, headers, body)
};

// The plain request at the start of `bytes`, or nothing (the bytes are then cpp-httplib's).
std::optional<PlainRequestView> ScanPlainRequest(std::string_view bytes);

// The request as cpp-httplib's parser gives it to the handlers (see above).
void FillPlainRequest(const PlainRequestView& view, httplib::Request& req);

}  // namespace bblib
