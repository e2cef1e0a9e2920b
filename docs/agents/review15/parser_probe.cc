// Review 15: what cpp-httplib 0.11.4 (Debian's libcpp-httplib.so) makes of header forms that
// Connection::CheckHeaderBytes (674874e) does not look at. Each case prints the headers the
// handlers see and how many bytes cpp-httplib consumed; the gtest cases assert the readings
// the review's findings rest on. Built by docs/agents/review15/build.sh.
#include <gtest/gtest.h>

#include <string>

#include "tests/server/httplib_reference.h"

namespace {

using bblib::testing::ParsedRequest;
using bblib::testing::ParseWithCppHttplib;

std::string Value(const ParsedRequest& p, const std::string& name) {
  for (const auto& [n, v] : p.headers) {
    if (n == name) return v;
  }
  return "<absent>";
}

void Print(const std::string& label, const std::string& bytes) {
  auto p = ParseWithCppHttplib(bytes);
  std::printf("%-40s ", label.c_str());
  if (!p) {
    std::printf("not parsed (cpp-httplib answers itself)\n");
    return;
  }
  std::printf("consumed=%zu/%zu body=%zu headers:", p->consumed, bytes.size(), p->body.size());
  for (const auto& [n, v] : p->headers) {
    std::string shown;
    for (char c : v) {
      if (c == '\r') shown += "\\r";
      else if (c == '\0') shown += "\\0";
      else shown += c;
    }
    std::printf(" [%s]=[%s]", n.c_str(), shown.c_str());
  }
  std::printf("\n");
}

const std::string kPost = "POST /x HTTP/1.1\r\nHost: h\r\n";

// cpp-httplib 0.11.4's parse_header percent-decodes every header value (decode_url): a
// Content-Length of "%31%30" frames a body of 10 bytes, one of "1%30" frames 10 where a
// lenient front end (atoi-style) frames 1. CheckHeaderBytes does not look at values, and
// CheckBodyFraming sees the decoded "10".
TEST(Review15Parser, HeaderValuesArePercentDecoded) {
  const std::string body = "0123456789";
  auto p = ParseWithCppHttplib(kPost + "Content-Length: %31%30\r\n\r\n" + body);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(Value(*p, "Content-Length"), "10");
  EXPECT_EQ(p->body, body);
  auto q = ParseWithCppHttplib(kPost + "Content-Length: 1%30\r\n\r\n" + body);
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(Value(*q, "Content-Length"), "10");
  EXPECT_EQ(q->body.size(), 10u);
  auto t = ParseWithCppHttplib("GET /x HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: %63hunked\r\n\r\n");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(Value(*t, "Transfer-Encoding"), "chunked");
}

// A bare CR inside a line is kept in the value: "X: a\rContent-Length: 5" is one header X for
// cpp-httplib (RFC 9112 2.2: a recipient must treat a bare CR as invalid or replace it by SP).
TEST(Review15Parser, ABareCrStaysInTheValue) {
  auto p = ParseWithCppHttplib(kPost + "X: a\rContent-Length: 5\r\nContent-Length: 0\r\n\r\n");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(Value(*p, "X"), "a\rContent-Length: 5");
  EXPECT_EQ(Value(*p, "Content-Length"), "0");
}

// Control bytes in a name are taken as part of it (RFC 9110 5.1: a name is a token).
TEST(Review15Parser, ControlBytesInANameMakeAnotherName) {
  const std::string nul_name = kPost + std::string("Content-Length\0: 5\r\n", 20) +
                               "Content-Length: 0\r\n\r\n";
  auto p = ParseWithCppHttplib(nul_name);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(Value(*p, "Content-Length"), "0");
  EXPECT_EQ(p->headers.size(), 3u);  // Host, "Content-Length\0", Content-Length
}

// A request line ended by a bare LF: how cpp-httplib reads it (so whether CheckHeaderBytes'
// refusal of it changed an answer).
TEST(Review15Parser, PrintForms) {
  Print("request line bare LF", "GET /x HTTP/1.1\nHost: h\r\n\r\n");
  Print("request line CR only", "GET /x HTTP/1.1\rHost: h\r\n\r\n");
  Print("empty line before request line", "\r\nGET /x HTTP/1.1\r\nHost: h\r\n\r\n");
  Print("value with tab and colon", "GET /x HTTP/1.1\r\nHost: h\r\nX: a:\tb\r\n\r\n");
  Print("empty value", "GET /x HTTP/1.1\r\nHost: h\r\nContent-Length:\r\n\r\n");
  Print("value of spaces", "GET /x HTTP/1.1\r\nHost: h\r\nContent-Length:   \r\n\r\n");
  Print("CL %35", kPost + "Content-Length: %35\r\n\r\n01234");
  Print("CL 1%30", kPost + "Content-Length: 1%30\r\n\r\n0123456789");
  Print("TE %63hunked", kPost + "Transfer-Encoding: %63hunked\r\n\r\n0\r\n\r\n");
  Print("bare CR in value", kPost + "X: a\rContent-Length: 5\r\nContent-Length: 0\r\n\r\n");
  Print("NUL in name", kPost + std::string("Content-Length\0: 5\r\n", 20) + "Content-Length: 0\r\n\r\n");
  Print("VT in name", kPost + "Content-Length\v: 5\r\nContent-Length: 0\r\n\r\n");
  Print("trailing space in value", kPost + "Content-Length: 5 \t\r\n\r\n01234");
  Print("CR CR LF line", kPost + "Content-Length: 5\r\r\n\r\n01234");
}

}  // namespace
