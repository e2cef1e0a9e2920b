#include "clients/cpp/http_transport.h"

#include <httplib.h>

#include <algorithm>
#include <thread>

#include "protocol/client_json.h"

namespace bblib::client {
namespace {

// The HTTP status table of server/http_server.cc (HttpStatusFor), read backwards.
StatusCode CodeForHttp(int http_status, const std::string& error_code) {
  switch (http_status) {
    case 400: return StatusCode::kInvalidArgument;
    case 401:
    case 403: return StatusCode::kFailedPrecondition;
    case 404: return StatusCode::kNotFound;
    case 409:
      return error_code == "failed_precondition" ? StatusCode::kFailedPrecondition
                                                 : StatusCode::kConflict;
    case 413: return StatusCode::kTooLarge;
    case 422: return StatusCode::kUnprocessable;
    case 503: return StatusCode::kUnavailable;
    default: return StatusCode::kInternal;
  }
}

bool Transient(int http_status) { return http_status == 503; }

}  // namespace

bool IsAuthError(const Status& status) {
  auto it = status.details().find("http_status");
  return status.code() == StatusCode::kFailedPrecondition && it != status.details().end() &&
         (it->second == "401" || it->second == "403");
}

Status StatusFromHttpError(int http_status, std::string_view body, const std::string& what) {
  Result<ErrorReply> reply = DecodeErrorJson(body);
  std::map<std::string, std::string> details;
  std::string message;
  std::string error_code;
  if (reply.ok()) {
    details = reply->details;
    message = reply->message;
    error_code = reply->code;
    details["error"] = error_code;
  } else {
    // Not bblib's error body (a proxy's page, say): say where it came from, not what it holds.
    message = what + ": HTTP " + std::to_string(http_status) + " without a bblib error body";
  }
  details["http_status"] = std::to_string(http_status);
  return Status(CodeForHttp(http_status, error_code), std::move(message), std::move(details));
}

HttpTransport::HttpTransport(ClientOptions options, ServerUrl url)
    : options_(std::move(options)), url_(std::move(url)) {}

HttpTransport::~HttpTransport() = default;

Result<std::unique_ptr<HttpTransport>> HttpTransport::Create(const ClientOptions& options) {
  BBLIB_ASSIGN_OR_RETURN(ServerUrl url, ParseServerUrl(options.url));
  if (options.retries < 0 || options.retries > 100) {
    return InvalidArgument("retries must be in 0..100", "retries");
  }
  if (options.timeout.count() <= 0 || options.backoff.count() < 0 ||
      options.max_backoff < options.backoff) {
    return InvalidArgument("timeout must be positive and 0 <= backoff <= max_backoff", "timeout");
  }
  auto transport = std::unique_ptr<HttpTransport>(new HttpTransport(options, url));
  auto http = std::make_unique<httplib::Client>(url.SchemeHostPort());
  if (!http->is_valid()) return InvalidArgument("bad server URL '" + options.url + "'", "url");
  http->set_keep_alive(true);
  http->set_tcp_nodelay(true);
  http->set_url_encode(false);  // targets are percent-encoded already
  http->set_follow_location(false);
  http->set_connection_timeout(options.timeout);
  http->set_read_timeout(options.timeout);
  http->set_write_timeout(options.timeout);
  transport->http_ = std::move(http);
  return transport;
}

Result<HttpReply> HttpTransport::Attempt(const HttpCall& call, const std::string& what) {
  httplib::Request request;
  request.method = call.method;
  request.path = url_.prefix + call.target;
  request.set_header("Accept", "application/json");
  // Small JSON bodies on a fast link: compression costs more than it saves.
  request.set_header("Accept-Encoding", "identity");
  const std::string& token =
      call.access == Access::kRead && !options_.read_token.empty() ? options_.read_token
                                                                    : options_.token;
  if (!token.empty()) request.set_header("Authorization", "Bearer " + token);
  if (call.method != "GET") {
    request.body = call.body;
    request.set_header("Content-Type", call.content_type);
  }
  httplib::Result result = http_->send(request);
  if (!result) {
    return Status(StatusCode::kUnavailable,
                  what + ": no answer (" + httplib::to_string(result.error()) + ")",
                  {{"url", url_.ToString()}});
  }
  HttpReply reply;
  reply.status = result->status;
  reply.body = std::move(result->body);
  reply.content_type = result->get_header_value("Content-Type");
  return reply;
}

Result<HttpReply> HttpTransport::Send(const HttpCall& call) {
  const std::string what = call.method + " " + url_.ToString() + call.target;
  const int attempts = call.retry ? 1 + options_.retries : 1;
  std::chrono::milliseconds delay = options_.backoff;
  Status last;
  for (int attempt = 1; attempt <= attempts; ++attempt) {
    if (attempt > 1) {
      // Bounded exponential backoff: the k-th retry waits min(backoff * 2^(k-1), max_backoff).
      std::this_thread::sleep_for(delay);
      delay = std::min(delay * 2, options_.max_backoff);
    }
    Result<HttpReply> reply = Attempt(call, what);
    if (reply.ok() && reply->status >= 200 && reply->status < 300) return reply;
    if (reply.ok()) {
      last = StatusFromHttpError(reply->status, reply->body, what);
      if (!Transient(reply->status)) return last;
    } else {
      last = reply.status();
    }
  }
  return last.With("attempts", std::to_string(attempts));
}

}  // namespace bblib::client
