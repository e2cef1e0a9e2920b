// The route handlers of the HTTP API, free of cpp-httplib types: a matched route, the method,
// the body and query parameters in, a reply out. The HTTP adapter (http_server.cc) calls them;
// tests and the fuzzer call them directly. Thread-safe as the Service is.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/status.h"
#include "server/http_router.h"

namespace bblib {

class Metrics;
class Service;

struct RouteReply {
  Status status;  // not ok: the adapter sends the error body with HttpStatusFor(code)
  int http_status = 200;
  std::string body;
  std::string content_type = "application/json";
};

using ParamGetter = std::function<std::optional<std::string>(const std::string& key)>;

RouteReply HandleRoute(Service& service, Metrics& metrics, const RouteMatch& match,
                       const std::string& method, const std::string& body,
                       const ParamGetter& param, const std::string& content_type);

// The one error body: {"error": {"code", "details", "message"}}.
std::string ErrorBody(const std::string& code, const std::string& message,
                      const std::map<std::string, std::string>& details);

}  // namespace bblib
