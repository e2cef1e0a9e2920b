// libFuzzer target: the checks made from the request line and headers before a body is read
// (server/http_router.h, server/http_guard.h). The input is split at '\n' into method, path,
// Host, Authorization, Transfer-Encoding, Content-Encoding and Content-Length. Invariants: a
// matched route re-matches from its pattern with its parameters and has the right write flag
// and cap; a wrong method lists only other methods, each of which matches; tokens pass exactly
// when the header is "Bearer <token>" for the route's kind; framing passes only for a plain
// body with a decimal Content-Length within the cap; every refusal has a message.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "server/http_guard.h"
#include "server/http_router.h"
#include "tests/fuzz/fuzz_check.h"

namespace bblib::fuzz {
namespace {

constexpr std::size_t kCap = 1000;
constexpr std::size_t kImportCap = 5000;

std::array<std::string, 7> SplitFields(std::string_view text) {
  std::array<std::string, 7> fields;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::size_t end = i + 1 == fields.size() ? text.size() : text.find('\n');
    if (end == std::string_view::npos) end = text.size();
    fields[i] = std::string(text.substr(0, end));
    text.remove_prefix(end == text.size() ? end : end + 1);
  }
  return fields;
}

// The pattern with each "{x}" replaced by the next parameter.
std::string Fill(const std::string& pattern, const std::vector<std::string>& params) {
  std::string out;
  std::size_t next = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '{') {
      FUZZ_CHECK(next < params.size());
      out += params[next++];
      i = pattern.find('}', i);
    } else {
      out += pattern[i];
    }
  }
  FUZZ_CHECK(next == params.size());
  return out;
}

void CheckRouter(const std::string& method, const std::string& path) {
  static const HttpRouter router(kCap, kImportCap);
  RouteMatch match = router.Match(method, path);
  if (match.kind == RouteMatch::Kind::kFound) {
    for (const auto& param : match.params) FUZZ_CHECK(!param.empty());
    RouteMatch again = router.Match(method, Fill(match.pattern, match.params));
    FUZZ_CHECK(again.kind == RouteMatch::Kind::kFound && again.route == match.route);
    FUZZ_CHECK(again.params == match.params);
    bool writes = (method == "POST" || method == "DELETE") && match.route != RouteId::kQuery;
    FUZZ_CHECK(match.writes == writes);
    FUZZ_CHECK(match.body_cap == (match.route == RouteId::kImport ? kImportCap : kCap));
  } else if (match.kind == RouteMatch::Kind::kWrongMethod) {
    FUZZ_CHECK(!match.allowed.empty());
    std::string_view allowed = match.allowed;
    while (!allowed.empty()) {
      std::size_t comma = allowed.find(", ");
      std::string other(allowed.substr(0, comma));
      FUZZ_CHECK(other != method);
      FUZZ_CHECK(router.Match(other, path).kind == RouteMatch::Kind::kFound);
      allowed.remove_prefix(comma == std::string_view::npos ? allowed.size() : comma + 2);
    }
  } else {
    for (const char* other : {"GET", "POST", "DELETE"}) {
      FUZZ_CHECK(router.Match(other, path).kind == RouteMatch::Kind::kNoPath);
    }
  }
}

void CheckAuthorization(const std::string& header) {
  const AuthConfig config{"w-token", "r-token"};
  for (bool writes : {false, true}) {
    auto failure = CheckAuth(config, writes, header);
    bool expected = header == "Bearer w-token" || (!writes && header == "Bearer r-token");
    FUZZ_CHECK(!failure.has_value() == expected);
    if (failure) {
      FUZZ_CHECK(failure->http_status == 401 || failure->http_status == 403);
      CheckRefusal(failure->status);
    }
    FUZZ_CHECK(!CheckAuth(AuthConfig{}, writes, header).has_value());
  }
  FUZZ_CHECK(ConstantTimeEquals(header, "Bearer w-token") == (header == "Bearer w-token"));
}

void CheckHost(const std::string& host) {
  FUZZ_CHECK(HostAllowed(host, "127.0.0.1", 8080, {host}));
  FUZZ_CHECK(HostAllowed(host, "0.0.0.0", 8080, {host}));
  if (HostAllowed(host, "0.0.0.0", 8080, {})) {
    // A wildcard bind takes "localhost", its own name and IP literals only: no other name
    // (a rebinding page's name has letters outside an IPv6 literal's brackets).
    std::string_view name = host;
    if (name.size() > 0 && name.front() == '[') {
      FUZZ_CHECK(name.find(']') != std::string_view::npos);
    } else {
      name = name.substr(0, name.find(':'));
      bool literal = !name.empty() && name.find_first_not_of("0123456789.") == std::string_view::npos;
      FUZZ_CHECK(literal || name == "localhost" || name == "0.0.0.0");
    }
  }
  if (HostAllowed(host, "127.0.0.1", 8080, {})) {
    FUZZ_CHECK(HostAllowed(host, "0.0.0.0", 8080, {}));
    bool named = false;
    for (std::string_view name : {"localhost", "127.0.0.1", "[::1]"}) {
      // "name:" (an empty port, RFC 7230 `port = *DIGIT`) is accepted too: found by this target,
      // harmless (the name must still be a loopback name), kept in regressions/.
      named = named || host == name || host == std::string(name) + ":8080" ||
              host == std::string(name) + ":";
    }
    FUZZ_CHECK(named);
  }
}

void CheckFraming(const std::string& te, const std::string& ce, const std::string& cl) {
  auto post = CheckBodyFraming(te, ce, cl, kCap, true);
  if (cl.empty() && te.empty() && (ce.empty() || ce == "identity")) {
    FUZZ_CHECK(post.has_value() && post->http_status == 411);  // a POST needs a length
  }
  if (post) {
    FUZZ_CHECK(post->http_status == 400 || post->http_status == 411 || post->http_status == 413 ||
               post->http_status == 415);
    CheckRefusal(post->status);
  }
  auto failure = CheckBodyFraming(te, ce, cl, kCap, false);
  if (failure) {
    int code = failure->http_status;
    FUZZ_CHECK(code == 400 || code == 411 || code == 413 || code == 415);
    CheckRefusal(failure->status);
    return;
  }
  FUZZ_CHECK(te.empty());
  FUZZ_CHECK(ce.empty() || ce == "identity");
  if (cl.empty()) return;
  std::size_t value = 0;
  for (char c : cl) {
    FUZZ_CHECK(c >= '0' && c <= '9');
    value = value * 10 + static_cast<std::size_t>(c - '0');
    FUZZ_CHECK(value <= kCap);
  }
}

}  // namespace
}  // namespace bblib::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace bblib::fuzz;
  auto f = SplitFields(AsText(data, size));
  CheckRouter(f[0], f[1]);
  CheckAuthorization(f[3]);
  CheckHost(f[2]);
  CheckFraming(f[4], f[5], f[6]);
  return 0;
}
