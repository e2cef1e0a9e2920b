// The C++ client's error side: URL checks, the HTTP status table read backwards, and the
// server's token and read-only refusals as auth errors.
#include <gtest/gtest.h>

#include "clients/cpp/http_transport.h"
#include "clients/cpp/server_url.h"
#include "tests/clients/client_helpers.h"

namespace bblib {
namespace {

using testing::Connect;
using testing::Detail;
using testing::TestServer;

TEST(ServerUrlTest, ParsesHostPortAndPrefix) {
  auto url = client::ParseServerUrl("http://127.0.0.1:8080");
  ASSERT_TRUE(url.ok()) << url.status().ToString();
  EXPECT_EQ(url->host, "127.0.0.1");
  EXPECT_EQ(url->port, 8080);
  EXPECT_EQ(url->prefix, "");
  auto prefixed = client::ParseServerUrl("HTTPS://robots.example/bblib/");
  ASSERT_TRUE(prefixed.ok()) << prefixed.status().ToString();
  EXPECT_EQ(prefixed->scheme, "https");
  EXPECT_EQ(prefixed->port, 443);
  EXPECT_EQ(prefixed->prefix, "/bblib");
  EXPECT_EQ(prefixed->ToString(), "https://robots.example:443/bblib");
  auto v6 = client::ParseServerUrl("http://[::1]:9000");
  ASSERT_TRUE(v6.ok()) << v6.status().ToString();
  EXPECT_EQ(v6->host, "[::1]");
  EXPECT_EQ(v6->port, 9000);
}

TEST(ServerUrlTest, RefusesMalformedUrls) {
  for (const char* bad : {"", "127.0.0.1:8080", "ftp://h:21", "http://", "http://:80",
                          "http://h:", "http://h:0", "http://h:65536", "http://h:8o",
                          "http://user:pw@h:80", "http://h:80/?q=1", "http://h:80/#f",
                          "http://h h:80", "http://[::1", "http://h:80/a b"}) {
    auto url = client::ParseServerUrl(bad);
    EXPECT_FALSE(url.ok()) << bad;
    EXPECT_EQ(url.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(Detail(url.status(), "field"), "url") << bad;
  }
  client::ClientOptions options;
  options.url = "http://127.0.0.1:99999";
  auto created = client::Client::Create(options);
  EXPECT_EQ(created.status().code(), StatusCode::kInvalidArgument);
  options.url = "http://127.0.0.1:8080";
  options.retries = -1;
  EXPECT_EQ(client::Client::Create(options).status().code(), StatusCode::kInvalidArgument);
}

TEST(ServerUrlTest, PercentEncodesAllButUnreserved) {
  EXPECT_EQ(client::PercentEncode("sim:ode-v1_a.b~"), "sim%3Aode-v1_a.b~");
  EXPECT_EQ(client::PercentEncode("a b/c&d=e"), "a%20b%2Fc%26d%3De");
}

TEST(StatusFromHttpErrorTest, MapsEveryStatusBackAndKeepsTheBody) {
  struct Case {
    int http;
    Status sent;
    StatusCode want;
  };
  const Case cases[] = {
      {400, InvalidArgument("bad", "/x"), StatusCode::kInvalidArgument},
      {404, NotFound("gone"), StatusCode::kNotFound},
      {409, Conflict("other content"), StatusCode::kConflict},
      {409, FailedPrecondition("locked"), StatusCode::kFailedPrecondition},
      {413, Status(StatusCode::kTooLarge, "big"), StatusCode::kTooLarge},
      {422, Unprocessable("unknown feature", "/state/x").With("index", "2"),
       StatusCode::kUnprocessable},
      {503, Status(StatusCode::kUnavailable, "later"), StatusCode::kUnavailable},
      {500, Internal("internal error"), StatusCode::kInternal},
      {405, InvalidArgument("method"), StatusCode::kInternal},
  };
  for (const auto& c : cases) {
    Status got = client::StatusFromHttpError(c.http, EncodeErrorJson(c.sent), "GET x");
    EXPECT_EQ(got.code(), c.want) << c.http;
    EXPECT_EQ(got.message(), c.sent.message()) << c.http;
    EXPECT_EQ(Detail(got, "http_status"), std::to_string(c.http));
    EXPECT_EQ(Detail(got, "error"), StatusCodeName(c.sent.code()));
    for (const auto& [key, value] : c.sent.details()) EXPECT_EQ(Detail(got, key), value);
    EXPECT_FALSE(client::IsAuthError(got));
  }
  Status proxy = client::StatusFromHttpError(502, "<html>bad gateway</html>", "GET http://h:1/v1");
  EXPECT_EQ(proxy.code(), StatusCode::kInternal);
  EXPECT_NE(proxy.message().find("GET http://h:1/v1"), std::string::npos) << proxy.ToString();
}

TEST(ClientAuthTest, TokensForReadsAndWrites) {
  HttpOptions options;
  options.token = "write-secret";
  options.read_token = "read-secret";
  TestServer server(options);
  auto anonymous = Connect(server);
  auto health = anonymous->GetHealth();
  EXPECT_TRUE(client::IsAuthError(health.status())) << health.status().ToString();
  EXPECT_EQ(Detail(health.status(), "http_status"), "401");
  EXPECT_EQ(Detail(health.status(), "error"), "unauthorized");

  client::ClientOptions reader_options;
  reader_options.read_token = "read-secret";
  auto reader = Connect(server, reader_options);
  EXPECT_TRUE(reader->GetHealth().ok());
  auto write = reader->PutBehavior("hexapod", testing::PatternBehavior());
  // Writes carry the write token only: none here.
  EXPECT_TRUE(client::IsAuthError(write.status())) << write.status().ToString();
  EXPECT_EQ(Detail(write.status(), "http_status"), "401");

  client::ClientOptions wrong_options;
  wrong_options.token = "nope";
  auto wrong = Connect(server, wrong_options);
  EXPECT_EQ(Detail(wrong->GetHealth().status(), "http_status"), "403");

  client::ClientOptions writer_options;
  writer_options.token = "write-secret";
  auto writer = Connect(server, writer_options);
  EXPECT_TRUE(writer->GetHealth().ok());  // the write token also grants reads
  auto put = writer->PutBehavior("hexapod", testing::PatternBehavior());
  ASSERT_TRUE(put.ok()) << put.status().ToString();
  EXPECT_TRUE(put->created);
  // Both tokens: reads carry the read token, writes the write token.
  client::ClientOptions both = writer_options;
  both.read_token = "read-secret";
  auto full = Connect(server, both);
  EXPECT_TRUE(full->ListBehaviors("hexapod").ok());
  EXPECT_TRUE(full->PutConfiguration("hexapod", testing::WalkConfiguration()).ok());
  EXPECT_EQ(server.service().Count("hexapod")->configurations, 1);
}

TEST(ClientAuthTest, ReadOnlyServerRefusesWritesAsForbidden) {
  testing::TempDir dir;
  std::string db = dir.File("shared.db");
  { TestServer writable({}, {}, db); }
  ServiceOptions read_only;
  read_only.read_only = true;
  TestServer server({}, read_only, db);
  auto c = Connect(server);
  auto put = c->PutBehavior("hexapod", testing::PatternBehavior());
  EXPECT_TRUE(client::IsAuthError(put.status())) << put.status().ToString();
  EXPECT_EQ(Detail(put.status(), "error"), "read_only");
  auto listed = c->ListBehaviors("hexapod");
  EXPECT_TRUE(listed.ok()) << listed.status().ToString();
}

TEST(ClientAuthTest, UnknownPrefixIsNotFound) {
  TestServer server;
  client::ClientOptions options;
  options.url = testing::ServerUrlOf(server) + "/elsewhere";
  auto c = client::Client::Create(options);
  ASSERT_TRUE(c.ok());
  auto health = (*c)->GetHealth();
  EXPECT_EQ(health.status().code(), StatusCode::kNotFound) << health.status().ToString();
}

}  // namespace
}  // namespace bblib
