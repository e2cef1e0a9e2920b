#include "server/http_guard.h"

#include <cctype>
#include <charconv>

namespace bblib {

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = static_cast<unsigned char>(diff | (static_cast<unsigned char>(a[i]) ^
                                              static_cast<unsigned char>(b[i])));
  }
  return diff == 0;
}

bool IsLoopbackHost(std::string_view host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  return host.substr(0, 4) == "127.";
}

std::optional<AuthFailure> CheckAuth(const AuthConfig& config, bool writes,
                                     std::string_view header) {
  bool need_write = writes && !config.write_token.empty();
  bool need_read = !writes && !config.read_token.empty();
  if (!need_write && !need_read) return std::nullopt;
  constexpr std::string_view kBearer = "Bearer ";
  if (header.size() <= kBearer.size() || header.substr(0, kBearer.size()) != kBearer) {
    return AuthFailure{401, Status(StatusCode::kFailedPrecondition,
                                   "this route needs a bearer token (Authorization: Bearer ...)")};
  }
  std::string_view token = header.substr(kBearer.size());
  bool ok_write = !config.write_token.empty() && ConstantTimeEquals(token, config.write_token);
  bool ok_read = !config.read_token.empty() && ConstantTimeEquals(token, config.read_token);
  if (need_write ? ok_write : (ok_read || ok_write)) return std::nullopt;
  return AuthFailure{403, Status(StatusCode::kFailedPrecondition, "the token is not valid for this route")};
}

bool HostAllowed(std::string_view host_header, std::string_view bound_host, int port,
                 const std::vector<std::string>& extra) {
  if (!IsLoopbackHost(bound_host)) return true;
  for (const auto& allowed : extra) {
    if (host_header == allowed) return true;
  }
  // Split "name:port" ("[::1]:port" for IPv6).
  std::string_view name = host_header;
  std::string_view port_text;
  std::size_t colon = host_header.rfind(':');
  std::size_t bracket = host_header.rfind(']');
  if (colon != std::string_view::npos && (bracket == std::string_view::npos || colon > bracket)) {
    name = host_header.substr(0, colon);
    port_text = host_header.substr(colon + 1);
  }
  // The port as a browser writes it: the decimal number, no sign, no leading zero (found by
  // fuzz_http_guard: "127.0.0.1:08080" was taken for port 8080; kept in its regressions).
  char decimal[16];
  auto [decimal_end, error] = std::to_chars(decimal, decimal + sizeof(decimal), port);
  (void)error;  // 16 characters hold any int
  if (!port_text.empty() &&
      port_text != std::string_view(decimal, static_cast<std::size_t>(decimal_end - decimal))) {
    return false;
  }
  return name == "localhost" || name == "127.0.0.1" || name == "[::1]" || name == bound_host;
}

std::optional<BodyFailure> CheckBodyFraming(std::string_view transfer_encoding,
                                            std::string_view content_encoding,
                                            std::string_view content_length, std::size_t cap) {
  if (!transfer_encoding.empty()) {
    return BodyFailure{411, Status(StatusCode::kInvalidArgument,
                                   "chunked or other transfer encodings are not accepted: send the "
                                   "body with a Content-Length")};
  }
  if (!content_encoding.empty() && content_encoding != "identity") {
    return BodyFailure{415, Status(StatusCode::kInvalidArgument,
                                   "compressed bodies (Content-Encoding) are not accepted")};
  }
  if (content_length.empty()) return std::nullopt;
  std::size_t length = 0;
  auto [ptr, error] =
      std::from_chars(content_length.data(), content_length.data() + content_length.size(), length);
  if (error != std::errc() || ptr != content_length.data() + content_length.size()) {
    return BodyFailure{400, Status(StatusCode::kInvalidArgument, "malformed Content-Length")};
  }
  if (length > cap) {
    return BodyFailure{413, Status(StatusCode::kTooLarge,
                                   "the body has " + std::to_string(length) +
                                       " bytes; this route accepts at most " +
                                       std::to_string(cap))};
  }
  return std::nullopt;
}

}  // namespace bblib
