// cpp-httplib 0.11.4's own request parser as a reference for bblib's plain-request scanner
// (server/plain_request.h): the bytes go through httplib::Server::process_request on a stream
// in memory, and what its handlers see is recorded. Used by plain_request_test and by the fuzz
// target fuzz_plain_request, which compare the two parsers.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bblib::testing {

// What the handlers of cpp-httplib were given for one request.
struct ParsedRequest {
  std::string method, target, path, version;
  // In the map's order, without the four cpp-httplib adds (REMOTE_ADDR, REMOTE_PORT,
  // LOCAL_ADDR, LOCAL_PORT).
  std::vector<std::pair<std::string, std::string>> headers;
  std::vector<std::pair<std::string, std::string>> params;  // of the query or a form body
  std::string body;
  std::size_t consumed = 0;  // bytes of the input that cpp-httplib read for the request
};

// The first request of `bytes` as cpp-httplib parses it; nothing when it does not reach a
// handler (a malformed request, a cut-off body).
std::optional<ParsedRequest> ParseWithCppHttplib(std::string_view bytes);

// The same record from bblib's scanner (with the body it found after the headers); nothing when
// it does not take the bytes or the body is not all there.
std::optional<ParsedRequest> ParseWithScanner(std::string_view bytes);

}  // namespace bblib::testing
