#include "server/http_answers.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "core/canonical.h"
#include "server/dashboard_routes.h"
#include "server/http_routes.h"
#include "server/http_server.h"

namespace bblib {

int HttpStatusFor(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return 200;
    case StatusCode::kInvalidArgument: return 400;
    case StatusCode::kUnprocessable: return 422;
    case StatusCode::kNotFound: return 404;
    case StatusCode::kConflict: return 409;
    case StatusCode::kFailedPrecondition: return 409;
    case StatusCode::kTooLarge: return 413;
    case StatusCode::kUnavailable: return 503;
    case StatusCode::kDataLoss: return 500;
    case StatusCode::kInternal: return 500;
  }
  return 500;
}

namespace {

// `text` as valid UTF-8: each byte that does not start a well-formed sequence (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF) becomes U+FFFD. Error messages quote
// client input (a path, a name), which may be any bytes; the error body must stay JSON.
std::string ValidUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t n = b < 0x80 ? 1 : (b >= 0xC2 && b <= 0xDF) ? 2 : (b >= 0xE0 && b <= 0xEF) ? 3
                    : (b >= 0xF0 && b <= 0xF4) ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (ok && n >= 3) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(b == 0xE0 && c1 < 0xA0) && !(b == 0xED && c1 >= 0xA0) &&
           !(b == 0xF0 && c1 < 0x90) && !(b == 0xF4 && c1 >= 0x90);
    }
    if (ok) {
      out.append(text.data() + i, n);
      i += n;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

}  // namespace

std::string ErrorBody(const std::string& code, const std::string& message,
                      const std::map<std::string, std::string>& details) {
  std::string out = "{\"error\":{\"code\":" + JsonQuote(ValidUtf8(code)) + ",\"details\":{";
  bool first = true;
  for (const auto& [key, value] : details) {
    if (!first) out += ",";
    first = false;
    out += JsonQuote(ValidUtf8(key)) + ":" + JsonQuote(ValidUtf8(value));
  }
  out += "},\"message\":" + JsonQuote(ValidUtf8(message)) + "}}";
  return out;
}

void SendJson(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_content(body, "application/json");
}

void SendError(httplib::Response& res, int http_status, const std::string& code,
               const std::string& message, const std::map<std::string, std::string>& details) {
  SendJson(res, http_status, ErrorBody(code, message, details));
}

void SendStatus(httplib::Response& res, const Status& status) {
  int http = HttpStatusFor(status.code());
  if (status.code() == StatusCode::kUnavailable) res.set_header("Retry-After", "1");
  // Internal failures keep their detail in the log, never in the response.
  if (http == 500) {
    std::fprintf(stderr, "bblib serve: internal error: %s\n", status.ToString().c_str());
    SendError(res, 500, "internal", "internal error", {});
    return;
  }
  SendError(res, http, StatusCodeName(status.code()), status.message(), status.details());
}

const httplib::Headers& SecurityHeaderMap(bool document) {
  static const httplib::Headers* const documents = [] {
    auto* map = new httplib::Headers;
    for (const auto& [name, value] : SecurityHeaders()) map->emplace(name, value);
    return map;
  }();
  static const httplib::Headers* const answers = [] {
    auto* map = new httplib::Headers;
    for (const auto& [name, value] : ApiSecurityHeaders()) map->emplace(name, value);
    return map;
  }();
  return document ? *documents : *answers;
}

void PoolPressure::Started() {
  // waiting_ first: between the two steps closing_ may exceed waiting_, which refuses a close
  // (the other order would allow one too many).
  if (waiting_.fetch_sub(1, std::memory_order_relaxed) == 1) {
    // Nobody waits any more: no close is owed (a stale close may have made more than waited).
    closing_.store(0, std::memory_order_relaxed);
    return;
  }
  int closing = closing_.load(std::memory_order_relaxed);
  while (closing > 0 &&
         !closing_.compare_exchange_weak(closing, closing - 1, std::memory_order_relaxed)) {
  }
}

bool PoolPressure::TakeClose() {
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count();
  int closing = closing_.load(std::memory_order_relaxed);
  while (true) {
    const int waiting = waiting_.load(std::memory_order_relaxed);
    const bool owed = closing < waiting;
    const bool stale =
        !owed && waiting > 0 && now - last_close_ns_.load(std::memory_order_relaxed) > stale_ns_;
    if (!owed && !stale) return false;
    if (closing_.compare_exchange_weak(closing, closing + 1, std::memory_order_relaxed)) {
      last_close_ns_.store(now, std::memory_order_relaxed);
      return true;
    }
  }
}

}  // namespace bblib
