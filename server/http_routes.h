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
  // The reply comes later, through the ReplyLater given to HandleRoute (the rest is unset).
  bool deferred = false;
};

using ParamGetter = std::function<std::optional<std::string>(const std::string& key)>;
// Takes a route's reply from the writer's answer thread, after the commit.
using ReplyLater = std::function<void(RouteReply)>;

// With `later`, a route that writes experiences (POST .../experiences) does not wait for its
// commit: it returns a reply with `deferred` set once the write is queued, and `later` gets
// the real reply after the commit (Service::RecordExperiencesAsync). Every other route, and
// every refusal before the write is queued, replies at once as without `later`.
RouteReply HandleRoute(Service& service, Metrics& metrics, const RouteMatch& match,
                       const std::string& method, const std::string& body,
                       const ParamGetter& param, const std::string& content_type,
                       const ReplyLater* later = nullptr);

// The one error body: {"error": {"code", "details", "message"}}.
std::string ErrorBody(const std::string& code, const std::string& message,
                      const std::map<std::string, std::string>& details);

}  // namespace bblib
