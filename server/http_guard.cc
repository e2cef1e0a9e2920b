#include "server/http_guard.h"

#include <arpa/inet.h>

#include <cctype>
#include <charconv>
#include <string>

#include "core/sha256.h"

namespace bblib {

namespace {

bool SameBytes(std::string_view a, std::string_view b) {  // a.size() == b.size()
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = static_cast<unsigned char>(diff | (static_cast<unsigned char>(a[i]) ^
                                              static_cast<unsigned char>(b[i])));
  }
  return diff == 0;
}

// Only these characters, then inet_pton (which would stop at an embedded NUL: "127.0.0.1\0x"
// passed for 127.0.0.1; found by fuzz_http_guard, kept in its regressions).
bool OnlyOf(std::string_view text, std::string_view allowed) {
  return !text.empty() && text.find_first_not_of(allowed) == std::string_view::npos;
}

bool IsIpv4Literal(std::string_view name, in_addr* out) {
  if (name.size() > 15 || !OnlyOf(name, "0123456789.")) return false;
  std::string text(name);
  return inet_pton(AF_INET, text.c_str(), out) == 1;
}

// "1.2.3.4" or "[::1]" (a Host header's IPv6 form): a name no DNS answer can rebind.
bool IsIpLiteral(std::string_view name) {
  in_addr v4{};
  if (IsIpv4Literal(name, &v4)) return true;
  if (name.size() < 3 || name.front() != '[' || name.back() != ']') return false;
  std::string text(name.substr(1, name.size() - 2));
  if (!OnlyOf(text, "0123456789abcdefABCDEF:.")) return false;
  in6_addr v6{};
  return inet_pton(AF_INET6, text.c_str(), &v6) == 1;
}

}  // namespace

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // The SHA-256 digests are compared, so the time depends on neither string's bytes nor on
  // how long the expected one is (comparing the strings themselves would return early on a
  // length mismatch and reveal the token's length).
  const std::string da = Sha256Hex(a);
  const std::string db = Sha256Hex(b);
  return SameBytes(da, db) && a.size() == b.size();
}

bool IsLoopbackHost(std::string_view host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr v4{};
  return IsIpv4Literal(host, &v4) && (ntohl(v4.s_addr) >> 24) == 127;  // 127.0.0.0/8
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
  for (const auto& allowed : extra) {  // a listed value as sent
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
  for (const auto& allowed : extra) {  // a listed name, with the bound port or none
    if (name == allowed) return true;
  }
  if (name == "localhost" || name == bound_host) return true;
  if (IsLoopbackHost(bound_host)) return name == "127.0.0.1" || name == "[::1]";
  // A wildcard or public bind: any IP literal (the machine's addresses; a rebinding attack needs
  // a name it controls, never a literal), "localhost", the bound name, or `extra`.
  return IsIpLiteral(name);
}

std::optional<BodyFailure> CheckBodyFraming(std::string_view transfer_encoding,
                                            std::string_view content_encoding,
                                            std::string_view content_length, std::size_t cap,
                                            bool needs_length) {
  if (!transfer_encoding.empty()) {
    return BodyFailure{411, Status(StatusCode::kInvalidArgument,
                                   "chunked or other transfer encodings are not accepted: send the "
                                   "body with a Content-Length")};
  }
  if (!content_encoding.empty() && content_encoding != "identity") {
    return BodyFailure{415, Status(StatusCode::kInvalidArgument,
                                   "compressed bodies (Content-Encoding) are not accepted")};
  }
  if (content_length.empty()) {
    if (!needs_length) return std::nullopt;
    // Without a length cpp-httplib would read a POST's body until the connection closes, past
    // any cap.
    return BodyFailure{411, Status(StatusCode::kInvalidArgument,
                                   "a POST needs a Content-Length (Content-Length: 0 for an "
                                   "empty body)")};
  }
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

std::optional<BodyFailure> CheckContentType(std::string_view content_type, bool yaml_allowed) {
  std::string_view media = content_type.substr(0, content_type.find(';'));
  while (!media.empty() && (media.back() == ' ' || media.back() == '\t')) media.remove_suffix(1);
  while (!media.empty() && (media.front() == ' ' || media.front() == '\t')) media.remove_prefix(1);
  std::string lower(media);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "application/json") return std::nullopt;
  if (yaml_allowed && (lower == "application/yaml" || lower == "application/x-yaml" ||
                       lower == "text/yaml" || lower == "text/x-yaml")) {
    return std::nullopt;
  }
  std::string expected = yaml_allowed ? "application/json or application/yaml" : "application/json";
  return BodyFailure{415, Status(StatusCode::kInvalidArgument,
                                 "send the body with Content-Type: " + expected +
                                     (content_type.empty() ? std::string(" (none given)")
                                                           : std::string(""))) };
}

}  // namespace bblib
