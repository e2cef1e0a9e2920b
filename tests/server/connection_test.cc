// The connection loop (server/http_connection.h): an answer that leaves a request's body unread
// ends its connection for every method and every kind of answer (no request smuggled in a
// body past the Host and token checks), a client that does not read its answer cannot hold a
// stop, pipelined requests are each answered, and a second server cannot share the port. The
// smuggling cases are the ones a review of session 12 reproduced against the old loop
// (cpp-httplib's own): each was answered with "Keep-Alive" and its body run and stored.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include "server/http_connection.h"
#include "server/http_server.h"
#include "tests/server/server_fixture.h"

namespace bblib {
namespace {

using testing::RawConnection;
using testing::TestServer;
using Clock = std::chrono::steady_clock;

// A POST of the behavior "smuggled" with a good Host: the body of the outer request.
std::string InnerRequest(int port) {
  const std::string body =
      R"({"name": "smuggled", "type": "parameter", "parameters": {"a": {"b": 1}}})";
  return "POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\nHost: 127.0.0.1:" +
         std::to_string(port) + "\r\nContent-Type: application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::string OneLength(std::size_t n) { return "Content-Length: " + std::to_string(n) + "\r\n"; }

// Sends `head` (a request line and headers without the final CRLF) declaring the inner request
// as its body (`lengths(n)`: the header lines that declare it), and the body 300 ms later, when
// the worker has read the headers and answered (bytes that come with the headers would be read
// with them). Expects the answer `status` saying "Connection: close", the connection closed
// after it, nothing more answered, and no behavior "smuggled" in the library.
void ExpectNotSmuggled(TestServer& server, const std::string& head, int status,
                       const std::function<std::string(std::size_t)>& lengths = OneLength) {
  const std::string inner = InnerRequest(server.port());
  RawConnection connection(server.port());
  ASSERT_TRUE(connection.Send(head + lengths(inner.size()) + "\r\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  (void)connection.Send(inner);  // may fail: the server may have closed the connection
  bool closed = false;
  const std::string answer = connection.ReadAnswer(&closed, std::chrono::seconds(3));
  EXPECT_EQ(answer.rfind("HTTP/1.1 " + std::to_string(status), 0), 0u) << answer;
  EXPECT_NE(answer.find("Connection: close"), std::string::npos) << answer;
  EXPECT_EQ(answer.find("Keep-Alive"), std::string::npos) << answer;
  std::string after;
  for (int i = 0; i < 3 && !closed; ++i) {
    after += connection.ReadAnswer(&closed, std::chrono::milliseconds(700));
  }
  EXPECT_TRUE(closed) << "the connection stayed open after the answer";
  EXPECT_EQ(after.find("HTTP/1.1"), std::string::npos) << "the body was run:\n" << after;
  auto client = server.Client();
  auto read = client.Get("/v1/casebases/hexapod/behaviors/smuggled");
  ASSERT_TRUE(read);
  EXPECT_EQ(read->status, 404) << read->body;
}

std::string GoodHost(const TestServer& server) {
  return "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
}

TEST(ConnectionTest, CppHttplibsOwnErrorsEndTheirConnection) {
  TestServer server;
  // A header line over cpp-httplib's limit: its 400, before any handler saw the request.
  ExpectNotSmuggled(server,
                    "POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\nHost: evil.example\r\n"
                    "Content-Type: application/json\r\nX-Pad: " +
                        std::string(9000, 'x') + "\r\n",
                    400);
  // A Range header cpp-httplib cannot parse: its 416, before any handler.
  ExpectNotSmuggled(server,
                    "POST /v1/casebases/hexapod/behaviors HTTP/1.1\r\nHost: evil.example\r\n"
                    "Content-Type: application/json\r\nRange: x\r\n",
                    416);
}

TEST(ConnectionTest, RefusedHeadAndOptionsRequestsEndTheirConnection) {
  TestServer server;
  // cpp-httplib writes no body for HEAD, so a close carried by the body never happened.
  ExpectNotSmuggled(server, "HEAD /v1/health HTTP/1.1\r\nHost: evil.example\r\n", 403);
  HttpOptions cors;
  cors.cors_origin = "http://lab.example";
  TestServer with_cors(cors);
  // A CORS preflight is answered with an empty 204.
  ExpectNotSmuggled(with_cors, "OPTIONS /v1/health HTTP/1.1\r\n" + GoodHost(with_cors), 204);
}

TEST(ConnectionTest, AGetThatDeclaresABodyIsRefusedAndEndsItsConnection) {
  TestServer server;
  // cpp-httplib reads no body of a GET: kept alive, the body would be the next request.
  ExpectNotSmuggled(server, "GET /v1/health HTTP/1.1\r\n" + GoodHost(server), 400);
  ExpectNotSmuggled(server, "HEAD /v1/health HTTP/1.1\r\n" + GoodHost(server), 400);
}

// Framing in doubt: two Content-Length headers (whichever comes first), or a length in a line
// that cpp-httplib skips or reads as another name (a bare LF, white space before the colon, no
// colon, obsolete line folding). A proxy in front may frame the body by that length; so each
// is refused with 400 and the connection ends, whatever else the request gets (found by the
// review of session 14: "Content-Length: 0" first kept the connection, and the body was run).
TEST(ConnectionTest, RequestsWhoseFramingIsInDoubtAreRefusedAndEndTheirConnection) {
  TestServer server;
  const std::string post = "POST /v1/casebases/hexapod/experiences HTTP/1.1\r\n" +
                           GoodHost(server) + "Content-Type: application/json\r\n";
  const std::string get = "GET /v1/casebases HTTP/1.1\r\n" + GoodHost(server);
  const auto zero_first = [](std::size_t n) { return "Content-Length: 0\r\n" + OneLength(n); };
  const auto zero_last = [](std::size_t n) { return OneLength(n) + "content-length: 0\r\n"; };
  ExpectNotSmuggled(server, post, 400, zero_first);
  ExpectNotSmuggled(server, post, 400, zero_last);
  ExpectNotSmuggled(server, get, 400, zero_first);
  // Refused for another reason first (no such route, a foreign Host): it still ends.
  ExpectNotSmuggled(server, "GET /nope HTTP/1.1\r\n" + GoodHost(server), 404, zero_first);
  ExpectNotSmuggled(server, "POST /v1/casebases/hexapod/query HTTP/1.1\r\nHost: evil.example\r\n",
                    403, zero_first);
  const auto bare_lf = [](std::size_t n) {
    return "Content-Length: 0\r\nContent-Length: " + std::to_string(n) + "\n";
  };
  const auto space_before_colon = [](std::size_t n) {
    return "Content-Length : " + std::to_string(n) + "\r\n";
  };
  const auto no_colon = [](std::size_t n) {
    return "Content-Length " + std::to_string(n) + "\r\nContent-Length: 0\r\n";
  };
  const auto folded = [](std::size_t n) {
    return "X-Note: a\r\n Content-Length: " + std::to_string(n) + "\r\n";
  };
  // Found by the review of session 14 (its second): control bytes before the colon, a CR
  // alone, and a percent-encoded digit (cpp-httplib decodes header values).
  const auto control_before_colon = [](std::size_t n) {
    return "Content-Length\v: " + std::to_string(n) + "\r\n";
  };
  const auto lone_cr = [](std::size_t n) {
    return "X-A: a\rContent-Length: " + std::to_string(n) + "\r\n";
  };
  const auto percent = [](std::size_t n) {
    std::string digits = std::to_string(n);
    const char last = digits.back();
    digits.pop_back();
    return "Content-Length: " + digits + "%3" + std::string(1, last) + "\r\n";
  };
  using Lengths = std::function<std::string(std::size_t)>;
  for (const Lengths& lengths : {Lengths(bare_lf), Lengths(space_before_colon), Lengths(no_colon),
                                 Lengths(folded), Lengths(control_before_colon), Lengths(lone_cr),
                                 Lengths(percent)}) {
    SCOPED_TRACE(lengths(7));
    ExpectNotSmuggled(server, get, 400, lengths);
    ExpectNotSmuggled(server, post, 400, lengths);
  }
  // Well-formed lines keep their connection: values with colons, inner spaces and tabs, an
  // empty value, every token character in a name, a length of 0.
  RawConnection connection(server.port());
  ASSERT_TRUE(connection.Send(get + "User-Agent: probe: 1 (a\tb)\r\nX-Empty:\r\n" +
                              "X~Token!#$%&'*+-.^_`|: v\r\nContent-Length: 0\r\n\r\n"));
  bool closed = false;
  const std::string answer = connection.ReadAnswer(&closed);
  EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer;
  EXPECT_NE(answer.find("Keep-Alive"), std::string::npos) << answer;
}

TEST(ConnectionTest, PipelinedRequestsAreEachAnswered) {
  TestServer server;
  RawConnection connection(server.port());
  const std::string get = "GET /v1/health HTTP/1.1\r\n" + GoodHost(server) + "\r\n";
  ASSERT_TRUE(connection.Send(get + get + get));  // one segment: read together
  std::string answers;
  bool closed = false;
  for (int i = 0; i < 6 && !closed; ++i) {
    answers += connection.ReadAnswer(&closed, std::chrono::milliseconds(500));
    std::size_t count = 0;
    for (std::size_t at = 0; (at = answers.find("HTTP/1.1 200", at)) != std::string::npos; ++at) {
      ++count;
    }
    if (count == 3) break;
  }
  std::size_t count = 0;
  for (std::size_t at = 0; (at = answers.find("HTTP/1.1 200", at)) != std::string::npos; ++at) {
    ++count;
  }
  EXPECT_EQ(count, 3u) << answers;
  EXPECT_FALSE(closed);
}

// cpp-httplib bounds a header line (8 KB) but not how many there are: a client sending header
// lines without end, faster than the worker reads them, was never cut (a review measured 400 MB
// read in 4.9 s, the server growing by 600 MB). The request line and headers are now capped at
// kHeaderCap: past it the request is a 400 and its connection ends.
TEST(ConnectionTest, AnEndlessHeaderSectionIsRefusedAfterTheCap) {
  TestServer server;
  RawConnection connection(server.port());
  ASSERT_TRUE(connection.Send("GET /v1/health HTTP/1.1\r\n" + GoodHost(server)));
  const std::string line = "X-Pad: " + std::string(4000, 'a') + "\r\n";
  std::size_t sent = 0;
  while (sent < 4 * kHeaderCap && connection.Send(line)) sent += line.size();  // bounded
  bool closed = false;
  // At once: well within the 5 s read timeout that would end a stalled header section too.
  std::string answer = connection.ReadAnswer(&closed, std::chrono::seconds(2));
  EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << answer.substr(0, 200);
  for (int i = 0; i < 3 && !closed; ++i) {
    answer += connection.ReadAnswer(&closed, std::chrono::milliseconds(500));
  }
  EXPECT_TRUE(closed);
  // Headers just under the cap are served.
  RawConnection fits(server.port());
  std::string request = "GET /v1/health HTTP/1.1\r\n" + GoodHost(server);
  while (request.size() + line.size() + 2 < kHeaderCap) request += line;
  ASSERT_TRUE(fits.Send(request + "\r\n"));
  const std::string served = fits.ReadAnswer(&closed, std::chrono::seconds(5));
  EXPECT_EQ(served.rfind("HTTP/1.1 200", 0), 0u) << served.substr(0, 200);
}

// A client that reads nothing of a 4.9 MB answer: each wait for room to send takes up to the
// write timeout (5 s), and it held the stop for about 10 s before (the review's measurement:
// 9 950 ms). Now Stop lets answers wait 1 s at most.
TEST(ConnectionTest, AClientThatDoesNotReadItsAnswerDoesNotHoldTheStop) {
  HttpOptions options;
  options.threads = 2;
  TestServer server(options);
  {
    auto client = server.Client();
    client.set_read_timeout(60, 0);
    auto stored =
        client.Post("/v1/casebases/hexapod/behaviors", testing::BigBehaviorJson(), "application/json");
    ASSERT_TRUE(stored && stored->status == 201);
  }
  RawConnection reader(server.port(), 4096);
  ASSERT_TRUE(reader.Send("GET /v1/casebases/hexapod/behaviors/big HTTP/1.1\r\n" +
                          GoodHost(server) + "\r\n"));
  ASSERT_TRUE(reader.ReadableWithin(std::chrono::seconds(10)));  // its answer started
  std::this_thread::sleep_for(std::chrono::milliseconds(200));   // the send waits for room
  const auto start = Clock::now();
  server.Shutdown();
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
  EXPECT_LT(took.count(), 2000);
}

// cpp-httplib's default socket options set SO_REUSEPORT: a second server then bound the same
// port and the kernel spread the connections over two libraries.
TEST(ConnectionTest, ASecondServerCannotBindThePortOfARunningOne) {
  TestServer first;
  HttpOptions options;
  options.port = first.port();
  HttpServer second(&first.service(), nullptr, options);
  auto bound = second.Bind();
  EXPECT_FALSE(bound.ok()) << "bound port " << first.port() << " a second time";
  auto client = first.Client();
  auto health = client.Get("/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

}  // namespace
}  // namespace bblib
