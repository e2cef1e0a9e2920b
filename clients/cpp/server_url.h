// ServerUrl: a bblib server's base URL, "http://host:port[/prefix]" (https too), parsed and
// checked before any connection is made. Plain value, thread-compatible.
#pragma once

#include <string>
#include <string_view>

#include "core/status.h"

namespace bblib::client {

struct ServerUrl {
  std::string scheme;  // "http" or "https"
  std::string host;    // a name, an IPv4 address or "[v6]" in brackets
  int port = 0;        // 1..65535 (80 or 443 when the URL gives none)
  std::string prefix;  // "" or "/path" without a trailing slash, prepended to every route

  // "http://127.0.0.1:8080/prefix": what errors name.
  std::string ToString() const;
  // "http://127.0.0.1:8080": what cpp-httplib's client takes.
  std::string SchemeHostPort() const;
};

// Parses `url`; errors are kInvalidArgument with details "field" = "url" and say what is wrong
// (scheme, empty host, bad port, user info, query or fragment).
Result<ServerUrl> ParseServerUrl(std::string_view url);

// Percent-encodes everything but RFC 3986's unreserved characters (A-Z a-z 0-9 - . _ ~), for
// path segments and query values.
std::string PercentEncode(std::string_view text);

}  // namespace bblib::client
