// HttpTransport: the client's one keep-alive HTTP connection to a bblib server (a cpp-httplib
// client with TCP_NODELAY), the bearer token per access, bounded exponential-backoff retries for
// retryable calls, and the mapping of HTTP answers back to Status values.
//
// Ownership: owns its cpp-httplib client. Thread-safety: not thread-safe; one transport (one
// Client) per thread. Failures: a connection failure is kUnavailable naming the URL; an error
// answer becomes the Status of StatusFromHttpError.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "clients/cpp/client_types.h"
#include "clients/cpp/server_url.h"
#include "core/status.h"

namespace httplib {
class Client;
}

namespace bblib::client {

enum class Access { kRead, kWrite };

struct HttpCall {
  std::string method = "GET";  // GET, POST or DELETE
  std::string target;          // route and query, such as "/v1/casebases/hexapod/stats?setup=sim"
  std::string body;
  std::string content_type = "application/json";
  Access access = Access::kRead;
  // Resend after a connection failure or a 503, with the same body: only for reads and for
  // writes the server deduplicates (experiences, by experience_id).
  bool retry = false;
};

struct HttpReply {
  int status = 0;  // 2xx
  std::string body;
  std::string content_type;
};

// Maps an error answer to a Status: 400 kInvalidArgument, 401/403 kFailedPrecondition (see
// IsAuthError), 404 kNotFound, 409 kConflict (kFailedPrecondition when the body says
// "failed_precondition", a locked library), 413 kTooLarge, 422 kUnprocessable,
// 503 kUnavailable, others kInternal. The server's message and details are kept, with details
// "http_status" and "error" (the body's code) added; `what` ("POST http://...") prefixes bodies
// that are not the error body.
Status StatusFromHttpError(int http_status, std::string_view body, const std::string& what);

class HttpTransport {
 public:
  static Result<std::unique_ptr<HttpTransport>> Create(const ClientOptions& options);
  ~HttpTransport();
  HttpTransport(const HttpTransport&) = delete;
  HttpTransport& operator=(const HttpTransport&) = delete;

  // Sends `call` (retrying when it allows) and returns a 2xx reply or the error.
  Result<HttpReply> Send(const HttpCall& call);

  const ServerUrl& url() const { return url_; }

 private:
  HttpTransport(ClientOptions options, ServerUrl url);
  // One attempt: the reply, or kUnavailable when no answer came.
  Result<HttpReply> Attempt(const HttpCall& call, const std::string& what);

  ClientOptions options_;
  ServerUrl url_;
  std::unique_ptr<httplib::Client> http_;
};

}  // namespace bblib::client
