// Plain requests read by bblib's connection loop without cpp-httplib's parser (docs/server.md,
// "Plain requests"). cpp-httplib 0.11.4 reads a request line and its headers a byte at a time
// through Stream::read, matches the request line with a std::regex, URL-decodes every header
// value, and adds four headers of its own (REMOTE_ADDR, ...): about 5 us of an ingest request's
// 110 us. The hot requests (robots posting experiences, controllers posting queries) are small
// and plain, so the loop reads those itself, when all of the request is in its buffer already.
//
// ScanPlainRequest takes only the plainest form, byte for byte, when its request line and headers
// are all in the input (the body may still be arriving), and anything else is left to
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
// - Content-Length present (the body is read by that length, as cpp-httplib reads it).
// Not taken, so cpp-httplib decides as before: Transfer-Encoding, Content-Encoding, Expect,
// Range, HTTP/1.0, obsolete line folding, bare LF, tabs, control or non-ASCII bytes, duplicates.
//
// For what it takes, FillPlainRequest gives the httplib::Request that cpp-httplib would have
// given the pre-routing handler (method, target, path, version, the headers as sent), without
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
  bool close = false;  // "Connection: close"
  std::size_t head_size = 0;       // the request line and headers, with the blank line
  std::size_t content_length = 0;  // the body's declared length
  std::string_view body;  // what of the body is in the input (all of it when complete())
  bool complete() const { return body.size() == content_length; }
};

// The plain request at the start of `bytes`, or nothing (the bytes are then cpp-httplib's).
std::optional<PlainRequestView> ScanPlainRequest(std::string_view bytes);

// Whether cpp-httplib 0.11.4 (Debian's, built with zlib and brotli) compresses a JSON answer for
// a request with this Accept-Encoding value: when it names gzip or br anywhere.
bool CompressesFor(std::string_view accept_encoding);

// The request as cpp-httplib's parser gives it to the pre-routing handler (see above): all
// but the body, which the caller reads (content_length bytes after head_size).
void FillPlainRequest(const PlainRequestView& view, httplib::Request& req);

}  // namespace bblib
