// Request checks made from the headers alone, before a body is read: bearer tokens (compared in
// constant time), the Host header against the bound address (no DNS rebinding from a browser),
// and body framing (Content-Length within the route's cap; chunked and compressed bodies are
// refused because the cap could not be enforced on them). Pure functions, thread-safe.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace bblib {

// Compares two strings in time that depends only on their lengths.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackHost(std::string_view host);

struct AuthConfig {
  std::string write_token;  // empty: writes need no token
  std::string read_token;   // empty: reads need no token (the write token also grants reads)
};

// nullopt when allowed; otherwise 401 (missing credentials) or 403 (wrong token) with a Status.
struct AuthFailure {
  int http_status = 401;
  Status status;
};
std::optional<AuthFailure> CheckAuth(const AuthConfig& config, bool writes,
                                     std::string_view authorization_header);

// Hosts a request may name (with the bound port or none): `extra`; "localhost" and the bound
// name; with a loopback bind also 127.0.0.1 and [::1]; with a wildcard or public bind any IP
// literal. A name is refused unless listed (--allow-host): a page that rebinds its own DNS name
// to this machine sends that name, never a literal address.
bool HostAllowed(std::string_view host_header, std::string_view bound_host, int port,
                 const std::vector<std::string>& extra);

// Body framing checks: returns the HTTP status (411, 413, 415) and a Status, or nullopt.
struct BodyFailure {
  int http_status = 413;
  Status status;
};
// `needs_length`: the method's body is read (POST), so a missing Content-Length is a 411.
std::optional<BodyFailure> CheckBodyFraming(std::string_view transfer_encoding,
                                            std::string_view content_encoding,
                                            std::string_view content_length, std::size_t cap,
                                            bool needs_length);

// A POST's media type: application/json (parameters such as charset allowed), and with
// `yaml_allowed` (import) also application/yaml, application/x-yaml, text/yaml, text/x-yaml;
// otherwise 415. This is also what keeps a web page from posting to the server: a browser sends
// a cross-site POST without asking the server first only as text/plain or a form.
std::optional<BodyFailure> CheckContentType(std::string_view content_type, bool yaml_allowed);

}  // namespace bblib
