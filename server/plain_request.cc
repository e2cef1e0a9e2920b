#include "server/plain_request.h"

#include <httplib.h>

#include <string>

namespace bblib {

namespace {

constexpr std::string_view kCrlf = "\r\n";

bool PathByte(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
         c == '_' || c == '.' || c == '-';
}

// A header value's byte: printable ASCII without '%' (cpp-httplib URL-decodes header values).
bool ValueByte(char c) { return c >= 0x20 && c <= 0x7e && c != '%'; }

char Lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

bool SameName(std::string_view a, std::string_view lower) {
  if (a.size() != lower.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (Lower(a[i]) != lower[i]) return false;
  }
  return true;
}

enum class Name { kHost, kContentType, kContentLength, kAuthorization, kConnection, kUserAgent,
                  kAccept, kAcceptEncoding, kCount };

std::optional<Name> KnownName(std::string_view name) {
  static_assert(static_cast<std::size_t>(Name::kCount) == kPlainHeaderMax);
  static constexpr std::array<std::string_view, kPlainHeaderMax> kNames = {
      "host", "content-type", "content-length", "authorization", "connection", "user-agent",
      "accept", "accept-encoding"};
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (SameName(name, kNames[i])) return static_cast<Name>(i);
  }
  return std::nullopt;
}

}  // namespace

std::optional<PlainRequestView> ScanPlainRequest(std::string_view bytes) {
  constexpr std::string_view kMethod = "POST ";
  constexpr std::string_view kVersion = " HTTP/1.1";
  if (bytes.substr(0, kMethod.size()) != kMethod) return std::nullopt;
  const std::size_t line_end = bytes.find(kCrlf);
  if (line_end == std::string_view::npos || line_end < kMethod.size() + 1 + kVersion.size()) {
    return std::nullopt;
  }
  const std::string_view line = bytes.substr(0, line_end);
  if (line.substr(line.size() - kVersion.size()) != kVersion) return std::nullopt;
  PlainRequestView view;
  view.path = line.substr(kMethod.size(), line.size() - kMethod.size() - kVersion.size());
  if (view.path.empty() || view.path.size() > kPlainPathMax || view.path[0] != '/') {
    return std::nullopt;
  }
  for (char c : view.path) {
    if (!PathByte(c)) return std::nullopt;
  }
  std::size_t pos = line_end + kCrlf.size();
  unsigned seen = 0;  // a bit per known name
  std::optional<std::size_t> length;
  for (;;) {
    const std::size_t end = bytes.find(kCrlf, pos);
    if (end == std::string_view::npos) return std::nullopt;  // not all here yet
    if (end == pos) {  // the blank line
      pos = end + kCrlf.size();
      break;
    }
    if (view.header_count == kPlainHeaderMax) return std::nullopt;
    const std::string_view header = bytes.substr(pos, end - pos);
    const std::size_t colon = header.find(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 2 >= header.size() ||
        header[colon + 1] != ' ') {
      return std::nullopt;
    }
    const std::string_view name = header.substr(0, colon);
    const std::string_view value = header.substr(colon + 2);
    for (char c : value) {
      if (!ValueByte(c)) return std::nullopt;
    }
    if (value.front() == ' ' || value.back() == ' ') return std::nullopt;
    const std::optional<Name> known = KnownName(name);
    if (!known) return std::nullopt;
    const unsigned bit = 1u << static_cast<unsigned>(*known);
    if ((seen & bit) != 0) return std::nullopt;  // a duplicate
    seen |= bit;
    switch (*known) {
      case Name::kContentLength: {
        if (value.size() > 9) return std::nullopt;
        std::size_t n = 0;
        for (char c : value) {
          if (c < '0' || c > '9') return std::nullopt;
          n = n * 10 + static_cast<std::size_t>(c - '0');
        }
        length = n;
        break;
      }
      case Name::kConnection:
        if (value == "close") {
          view.close = true;
        } else if (value != "keep-alive") {
          return std::nullopt;
        }
        break;
      case Name::kContentType:
        // cpp-httplib reads these bodies as forms (PreRoute refuses both types anyway).
        if (value.rfind("multipart/form-data", 0) == 0 ||
            value.rfind("application/x-www-form-urlencoded", 0) == 0) {
          return std::nullopt;
        }
        break;
      case Name::kAcceptEncoding:
        if (CompressesFor(value)) return std::nullopt;
        break;
      default: break;
    }
    view.headers[view.header_count++] = {name, value};
    pos = end + kCrlf.size();
  }
  if (!length) return std::nullopt;
  view.head_size = pos;
  view.content_length = *length;
  view.body = bytes.substr(pos, *length);  // what is here of it
  return view;
}

bool CompressesFor(std::string_view accept_encoding) {
  return accept_encoding.find("gzip") != std::string_view::npos ||
         accept_encoding.find("br") != std::string_view::npos;
}

void FillPlainRequest(const PlainRequestView& view, httplib::Request& req) {
  req.method = "POST";
  req.version = "HTTP/1.1";
  req.path.assign(view.path);
  req.target.assign(view.path);
  for (std::size_t i = 0; i < view.header_count; ++i) {
    req.headers.emplace(std::string(view.headers[i].name), std::string(view.headers[i].value));
  }
}

}  // namespace bblib
