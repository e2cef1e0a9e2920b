#include "clients/cpp/server_url.h"

#include <cctype>
#include <charconv>

namespace bblib::client {
namespace {

Status UrlError(std::string_view url, const std::string& why) {
  return InvalidArgument("bad server URL '" + std::string(url) + "': " + why +
                             " (expected http://HOST:PORT)",
                         "url");
}

bool HostCharOk(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_';
}

}  // namespace

std::string ServerUrl::SchemeHostPort() const {
  return scheme + "://" + host + ":" + std::to_string(port);
}

std::string ServerUrl::ToString() const { return SchemeHostPort() + prefix; }

Result<ServerUrl> ParseServerUrl(std::string_view url) {
  ServerUrl out;
  std::size_t sep = url.find("://");
  if (sep == std::string_view::npos) return UrlError(url, "no scheme");
  std::string scheme(url.substr(0, sep));
  for (char& c : scheme) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (scheme != "http" && scheme != "https") {
    return UrlError(url, "scheme '" + scheme + "' is not http or https");
  }
  out.scheme = scheme;
  std::string_view rest = url.substr(sep + 3);
  if (rest.find_first_of("?#") != std::string_view::npos) {
    return UrlError(url, "a query or fragment is not allowed");
  }
  std::size_t slash = rest.find('/');
  std::string_view authority = rest.substr(0, slash);
  std::string_view path = slash == std::string_view::npos ? "" : rest.substr(slash);
  if (authority.find('@') != std::string_view::npos) {
    return UrlError(url, "user info is not allowed (use the token option)");
  }
  // Host: "[v6]" or a name; then an optional ":port".
  std::string_view port_text;
  if (!authority.empty() && authority.front() == '[') {
    std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return UrlError(url, "unclosed '[' in the host");
    out.host = std::string(authority.substr(0, close + 1));
    std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') return UrlError(url, "junk after the IPv6 address");
      port_text = after.substr(1);
      if (port_text.empty()) return UrlError(url, "empty port");
    }
  } else {
    std::size_t colon = authority.find(':');
    out.host = std::string(authority.substr(0, colon));
    if (colon != std::string_view::npos) {
      port_text = authority.substr(colon + 1);
      if (port_text.empty()) return UrlError(url, "empty port");
    }
    for (char c : out.host) {
      if (!HostCharOk(c)) return UrlError(url, "the host has a character that is not allowed");
    }
  }
  if (out.host.empty() || out.host == "[]") return UrlError(url, "empty host");
  out.port = scheme == "https" ? 443 : 80;
  if (!port_text.empty()) {
    int port = -1;
    auto [ptr, error] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (error != std::errc() || ptr != port_text.data() + port_text.size() || port < 1 ||
        port > 65535) {
      return UrlError(url, "port '" + std::string(port_text) + "' is not in 1..65535");
    }
    out.port = port;
  }
  while (!path.empty() && path.back() == '/') path.remove_suffix(1);
  for (char c : path) {
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
      return UrlError(url, "the path has a space or a non-ASCII character");
    }
  }
  out.prefix = std::string(path);
  return out;
}

std::string PercentEncode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 0xF];
    }
  }
  return out;
}

}  // namespace bblib::client
