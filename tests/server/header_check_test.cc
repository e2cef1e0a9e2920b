// HeaderSectionCheck (server/header_check.h): the faults it names in a request line and header
// section, fed whole or a byte at a time, and the well-formed sections it passes. The HTTP
// behaviour (400, the connection ends, no body run) is ConnectionTest's
// RequestsWhoseFramingIsInDoubtAreRefusedAndEndTheirConnection.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/header_check.h"

namespace bblib {
namespace {

// The fault for `section`, fed whole; the same when it is fed a byte at a time.
std::string FaultOf(const std::string& section) {
  HeaderSectionCheck whole;
  whole.Feed(section.data(), section.size());
  HeaderSectionCheck bytes;
  for (char c : section) bytes.Feed(&c, 1);
  const std::string a = whole.fault() != nullptr ? whole.fault() : "";
  const std::string b = bytes.fault() != nullptr ? bytes.fault() : "";
  EXPECT_EQ(a, b) << ::testing::PrintToString(section);
  return a;
}

const std::string kLine = "POST /v1/casebases/hexapod/experiences HTTP/1.1\r\n";

TEST(HeaderSectionCheckTest, WellFormedSectionsPass) {
  const std::vector<std::string> fine = {
      kLine + "\r\n",
      kLine + "Host: 127.0.0.1:8080\r\nContent-Length: 19\r\n\r\n",
      kLine + "content-length:19\r\nCONTENT-LENGTH:  7 \r\n\r\n",  // two: PreRoute refuses them
      kLine + "User-Agent: probe: 1 (a\tb)\r\nX-Empty:\r\nX-Bytes: caf\xc3\xa9 %41\r\n\r\n",
      kLine + "X~Token!#$%&'*+-.^_`|: v\r\n\r\n",
      kLine + "Content-Lengthy: 1%30\r\nContent-Len: x\r\n\r\n",  // not Content-Length
      "GET /a%20b?q=1:2 HTTP/1.1\r\n\r\n",  // the request line is cpp-httplib's to parse
  };
  for (const std::string& section : fine) EXPECT_EQ(FaultOf(section), "") << section;
}

TEST(HeaderSectionCheckTest, EachFaultIsNamed) {
  const struct {
    std::string section;
    std::string fault;  // a part of the message
  } cases[] = {
      {kLine + "Host: a\nContent-Length: 5\r\n\r\n", "bare LF"},
      {"POST / HTTP/1.1\n\r\n", "bare LF"},
      {kLine + "X-A: a\rContent-Length: 5\r\n\r\n", "CR in the header section"},
      {kLine + "Content-Length 5\r\n\r\n", "no colon"},
      {kLine + "Content-Length : 5\r\n\r\n", "token character"},
      {kLine + "Content-Length\v: 5\r\n\r\n", "token character"},
      {kLine + std::string("Content-Length\0: 5\r\n\r\n", 22), "token character"},
      {kLine + ": 5\r\n\r\n", "empty"},
      {kLine + "X-A: a\r\n Content-Length: 5\r\n\r\n", "folding"},
      {kLine + "X-A: a\r\n\tContent-Length: 5\r\n\r\n", "folding"},
      {kLine + "Content-Length: 1%30\r\n\r\n", "more than digits"},
      {kLine + "content-LENGTH: +5\r\n\r\n", "more than digits"},
      {kLine + "Content-Length: 5, 5\r\n\r\n", "more than digits"},
  };
  for (const auto& c : cases) {
    const std::string fault = FaultOf(c.section);
    EXPECT_NE(fault.find(c.fault), std::string::npos)
        << ::testing::PrintToString(c.section) << " gave \"" << fault << "\"";
  }
}

TEST(HeaderSectionCheckTest, StartForgetsTheLastRequest) {
  HeaderSectionCheck check;
  const std::string bad = kLine + "Host a\r\n\r\n";
  check.Feed(bad.data(), bad.size());
  ASSERT_NE(check.fault(), nullptr);
  check.Start();
  EXPECT_EQ(check.fault(), nullptr);
  const std::string good = kLine + "Host: a\r\n\r\n";
  check.Feed(good.data(), good.size());
  EXPECT_EQ(check.fault(), nullptr);
}

}  // namespace
}  // namespace bblib
