#include "server/http_guard.h"

#include <gtest/gtest.h>

#include "server/http_router.h"

namespace bblib {
namespace {

TEST(HttpGuardTest, ConstantTimeEquals) {
  EXPECT_TRUE(ConstantTimeEquals("secret", "secret"));
  EXPECT_FALSE(ConstantTimeEquals("secret", "secreT"));
  EXPECT_FALSE(ConstantTimeEquals("secret", "secret2"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
}

TEST(HttpGuardTest, AuthNeedsTheRightToken) {
  AuthConfig none;
  EXPECT_FALSE(CheckAuth(none, true, "").has_value());
  AuthConfig write_only{"w", ""};
  EXPECT_FALSE(CheckAuth(write_only, false, "").has_value());  // reads open
  EXPECT_EQ(CheckAuth(write_only, true, "")->http_status, 401);
  EXPECT_EQ(CheckAuth(write_only, true, "Bearer x")->http_status, 403);
  EXPECT_EQ(CheckAuth(write_only, true, "Basic w")->http_status, 401);
  EXPECT_FALSE(CheckAuth(write_only, true, "Bearer w").has_value());
  AuthConfig both{"w", "r"};
  EXPECT_FALSE(CheckAuth(both, false, "Bearer r").has_value());
  EXPECT_FALSE(CheckAuth(both, false, "Bearer w").has_value());
  EXPECT_EQ(CheckAuth(both, true, "Bearer r")->http_status, 403);
}

TEST(HttpGuardTest, HostHeaderMustNameTheLoopbackServer) {
  EXPECT_TRUE(HostAllowed("127.0.0.1:8080", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(HostAllowed("localhost:8080", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(HostAllowed("localhost", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(HostAllowed("[::1]:8080", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(HostAllowed("localhost:9090", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(HostAllowed("127.0.0.1:08080", "127.0.0.1", 8080, {}));  // fuzz finding
  EXPECT_FALSE(HostAllowed("127.0.0.1:+8080", "127.0.0.1", 8080, {}));
  // The port compared as its decimal text (no copy made since session 6): no prefix, no suffix.
  EXPECT_FALSE(HostAllowed("127.0.0.1:808", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(HostAllowed("127.0.0.1:80800", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(HostAllowed("127.0.0.1:8080 ", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(HostAllowed("127.0.0.1:65535", "127.0.0.1", 65535, {}));
  EXPECT_TRUE(HostAllowed("localhost:1", "127.0.0.1", 1, {}));
  EXPECT_FALSE(HostAllowed("evil.example:8080", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(HostAllowed("", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(HostAllowed("robot.lab:8080", "127.0.0.1", 8080, {"robot.lab:8080"}));
  // A wildcard or public bind: IP literals, localhost and listed names; no other name (a page
  // that rebinds its own name to this machine's address sends that name).
  EXPECT_TRUE(HostAllowed("192.168.1.5:8080", "0.0.0.0", 8080, {}));
  EXPECT_TRUE(HostAllowed("10.0.0.7", "0.0.0.0", 8080, {}));
  EXPECT_TRUE(HostAllowed("[fe80::1]:8080", "0.0.0.0", 8080, {}));
  EXPECT_TRUE(HostAllowed("localhost:8080", "0.0.0.0", 8080, {}));
  EXPECT_TRUE(HostAllowed("192.168.1.5:8080", "192.168.1.5", 8080, {}));
  EXPECT_TRUE(HostAllowed("robot.lab:8080", "0.0.0.0", 8080, {"robot.lab:8080"}));
  EXPECT_FALSE(HostAllowed("anything", "0.0.0.0", 8080, {}));
  EXPECT_FALSE(HostAllowed("evil.example:8080", "0.0.0.0", 8080, {}));
  EXPECT_FALSE(HostAllowed("robot.lab:8080", "192.168.1.5", 8080, {}));
  EXPECT_TRUE(HostAllowed("robot.lab:8080", "0.0.0.0", 8080, {"robot.lab"}));  // name alone
  EXPECT_FALSE(HostAllowed("robot.lab:9090", "0.0.0.0", 8080, {"robot.lab"}));  // port still
  // A listed value is taken as sent, before the port is read (fuzz_http_guard's invariant).
  EXPECT_TRUE(HostAllowed("127.0.0.1:08080", "127.0.0.1", 8080, {"127.0.0.1:08080"}));
  EXPECT_FALSE(HostAllowed("192.168.1.5:9090", "0.0.0.0", 8080, {}));
  EXPECT_FALSE(HostAllowed("1.2.3.4.5:8080", "0.0.0.0", 8080, {}));
  EXPECT_FALSE(HostAllowed("[not-an-ip]:8080", "0.0.0.0", 8080, {}));
  EXPECT_FALSE(HostAllowed(std::string_view("127.0.0.1\0evil:8080", 19), "0.0.0.0", 8080, {}));
}

TEST(HttpGuardTest, LoopbackHostsAreTheLoopbackAddressesNotNamesThatLookLikeThem) {
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("127.1.2.3"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_TRUE(IsLoopbackHost("::1"));
  EXPECT_FALSE(IsLoopbackHost("127.example.com"));
  EXPECT_FALSE(IsLoopbackHost("127.0.0.1.evil.example"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("192.168.1.5"));
}

TEST(HttpGuardTest, TokensCompareByContentAndLength) {
  EXPECT_TRUE(ConstantTimeEquals("secret-token", "secret-token"));
  EXPECT_FALSE(ConstantTimeEquals("secret-token", "secret-tokem"));
  EXPECT_FALSE(ConstantTimeEquals("secret-token", "secret-token-and-more"));
  EXPECT_FALSE(ConstantTimeEquals("", "x"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
}

TEST(HttpGuardTest, PostBodiesAreJsonOrForImportYaml) {
  EXPECT_FALSE(CheckContentType("application/json", false).has_value());
  EXPECT_FALSE(CheckContentType("application/json; charset=utf-8", false).has_value());
  EXPECT_FALSE(CheckContentType(" Application/JSON ", false).has_value());
  EXPECT_FALSE(CheckContentType("application/yaml", true).has_value());
  EXPECT_FALSE(CheckContentType("text/yaml", true).has_value());
  // What a browser posts cross-site without asking first, and anything else: 415.
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded",
                           "multipart/form-data; boundary=x", "", "application/jsonx"}) {
    auto failure = CheckContentType(type, true);
    ASSERT_TRUE(failure.has_value()) << type;
    EXPECT_EQ(failure->http_status, 415) << type;
  }
  EXPECT_EQ(CheckContentType("application/yaml", false)->http_status, 415);
}

TEST(HttpGuardTest, BodyFraming) {
  for (bool post : {false, true}) {
    EXPECT_FALSE(CheckBodyFraming("", "", "100", 1000, post).has_value());
    EXPECT_FALSE(CheckBodyFraming("", "", "0", 1000, post).has_value());
    EXPECT_EQ(CheckBodyFraming("chunked", "", "", 1000, post)->http_status, 411);
    EXPECT_EQ(CheckBodyFraming("", "gzip", "10", 1000, post)->http_status, 415);
    EXPECT_EQ(CheckBodyFraming("", "", "1001", 1000, post)->http_status, 413);
    EXPECT_EQ(CheckBodyFraming("", "", "-5", 1000, post)->http_status, 400);
    EXPECT_EQ(CheckBodyFraming("", "", "12abc", 1000, post)->http_status, 400);
  }
  // No length: no body for a GET or DELETE; a POST's body would be read until the connection
  // closes, past the cap.
  EXPECT_FALSE(CheckBodyFraming("", "identity", "", 1000, false).has_value());
  EXPECT_EQ(CheckBodyFraming("", "", "", 1000, true)->http_status, 411);
}

TEST(HttpRouterTest, MatchesRoutesMethodsAndParameters) {
  HttpRouter router(100, 1000);
  auto m = router.Match("GET", "/v1/casebases/hexapod/behaviors/planar~1a2b3c4d");
  ASSERT_EQ(m.kind, RouteMatch::Kind::kFound);
  EXPECT_EQ(m.route, RouteId::kBehavior);
  EXPECT_EQ(m.params, (std::vector<std::string>{"hexapod", "planar~1a2b3c4d"}));
  EXPECT_FALSE(m.writes);
  auto post = router.Match("POST", "/v1/casebases/hexapod/experiences");
  EXPECT_TRUE(post.writes);
  EXPECT_EQ(post.body_cap, 100u);
  EXPECT_EQ(router.Match("POST", "/v1/casebases/hexapod/import").body_cap, 1000u);
  EXPECT_FALSE(router.Match("POST", "/v1/casebases/hexapod/query").writes);
  auto wrong = router.Match("PUT", "/v1/casebases/hexapod/experiences");
  EXPECT_EQ(wrong.kind, RouteMatch::Kind::kWrongMethod);
  EXPECT_EQ(wrong.allowed, "DELETE, POST");
  EXPECT_EQ(router.Match("GET", "/v1/casebases//behaviors").kind, RouteMatch::Kind::kNoPath);
  EXPECT_EQ(router.Match("GET", "/v1/nothing").kind, RouteMatch::Kind::kNoPath);
}

}  // namespace
}  // namespace bblib
