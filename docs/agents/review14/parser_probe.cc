// Review 14: probes of ScanPlainRequest (server/plain_request.cc at 3554491) against cpp-httplib
// 0.11.4's own parser (tests/server/httplib_reference.cc, process_request on a memory stream).
// Built by hand, see docs/agents/review14/README.md:
//   g++ -std=c++20 -I<src> parser_probe.cc <src>/tests/server/httplib_reference.cc
//       <src>/server/plain_request.cc -lcpp-httplib -lgtest -lgtest_main -pthread
#include <gtest/gtest.h>

#include <httplib.h>

#include <optional>
#include <string>

#include "server/plain_request.h"
#include "tests/server/httplib_reference.h"

namespace {

using bblib::testing::ParsedRequest;
using bblib::testing::ParseWithCppHttplib;
using bblib::testing::ParseWithScanner;

const std::string kBody = R"({"experiences": []})";

std::string Post(const std::string& headers, const std::string& body = kBody) {
  return "POST /v1/casebases/hexapod/experiences HTTP/1.1\r\n" + headers + "\r\n" + body;
}

// What cpp-httplib's handlers see beyond ParsedRequest: params and files.
struct Extra {
  bool reached = false;
  std::size_t params = 0, files = 0, consumed = 0;
  int status = 0;
};

class Spy final : public httplib::Stream {
 public:
  explicit Spy(std::string_view b) : b_(b) {}
  bool is_readable() const override { return pos_ < b_.size(); }
  bool is_writable() const override { return true; }
  ssize_t read(char* p, std::size_t n) override {
    n = std::min(n, b_.size() - pos_);
    std::memcpy(p, b_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* p, std::size_t n) override {
    out_.append(p, n);
    return static_cast<ssize_t>(n);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = "1"; port = 1; }
  void get_local_ip_and_port(std::string& ip, int& port) const override { ip = "1"; port = 1; }
  socket_t socket() const override { return 0; }
  std::size_t pos_ = 0;
  std::string out_;
  std::string_view b_;
};

class Ref final : public httplib::Server {
 public:
  Ref() {
    Post(".*", [this](const httplib::Request& req, httplib::Response& res) {
      extra_.reached = true;
      extra_.params = req.params.size();
      extra_.files = req.files.size();
      res.status = 200;
    });
  }
  Extra Run(std::string_view bytes) {
    extra_ = {};
    Spy s(bytes);
    bool closed = false;
    (void)process_request(s, false, closed, nullptr);
    extra_.consumed = s.pos_;
    extra_.status = std::atoi(s.out_.substr(9, 3).c_str());
    return extra_;
  }
  Extra extra_;
};

// 3554491 takes form content types; cpp-httplib parses such bodies into req.params (urlencoded)
// or req.files (multipart), and refuses a multipart body without a valid boundary with 400.
// (Harmless in the server: CheckContentType refuses both with 415 before the body is read.
// Fixed at bed345d: the scanner leaves form types to cpp-httplib.)
TEST(ReviewParser, FormContentTypesAreTakenAt3554491) {
  const std::string form = "a=1&b=2";
  const std::string urlencoded =
      Post("Host: x\r\nContent-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
               std::to_string(form.size()) + "\r\n",
           form);
  const std::string multipart = Post(
      "Host: x\r\nContent-Type: multipart/form-data\r\nContent-Length: " +
          std::to_string(form.size()) + "\r\n",
      form);
  Ref ref;
  EXPECT_FALSE(ParseWithScanner(urlencoded).has_value())
      << "scanner takes urlencoded; cpp-httplib gives " << ref.Run(urlencoded).params << " params";
  EXPECT_FALSE(ParseWithScanner(multipart).has_value())
      << "scanner takes multipart; cpp-httplib answers " << ref.Run(multipart).status;
}

// cpp-httplib 0.11.4's read_headers skips a header line that ends with a bare LF, and one that
// parse_header refuses (no colon, nothing after it); a name with white space before the colon
// is a different name. The two-Content-Length refusal of 3554491 counts only what is left: a
// second length in such a line is invisible to it (a front end that accepts bare LF, or trims
// "Content-Length :", frames the body by it). Documents cpp-httplib's behaviour (passes).
TEST(ReviewParser, CppHttplibDropsLinesAFrontEndMayRead) {
  for (const std::string& hidden : {std::string("Content-Length: 40\n"),
                                    std::string("Content-Length : 40\r\n"),
                                    std::string("Content-Length:\r\n")}) {
    const std::string bytes =
        "GET /v1/casebases HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n" + hidden + "\r\n";
    std::optional<ParsedRequest> got = ParseWithCppHttplib(bytes);
    // GET is not routed by the reference's POST-only Spy; use the recording reference.
    ASSERT_TRUE(got.has_value()) << hidden;
    std::size_t lengths = 0;
    for (const auto& [name, value] : got->headers) {
      if (name == "Content-Length") ++lengths;
    }
    EXPECT_EQ(lengths, 1u) << ::testing::PrintToString(hidden);
    EXPECT_EQ(got->consumed, bytes.size());
  }
}

// Spot checks the mutation test reaches only by chance.
TEST(ReviewParser, EdgeFormsAgree) {
  const std::vector<std::string> inputs = {
      Post("HOST: x\r\nCONTENT-LENGTH: 0019\r\nCONTENT-TYPE: application/json\r\n"),
      Post("Host: x\r\nContent-Length: 000000019\r\n"),
      Post("Host: x\r\nContent-Length: 19\r\nAccept-Encoding: GZIP, BR\r\n"),
      Post("Host: x\r\nContent-Length: 19\r\nAccept-Encoding: deflate\r\n"),
      Post("Host: x\r\nContent-Length: 19\r\nUser-Agent: a  b ~!@#$^&*()_+{}|:\"<>?`-=[]\\;',./\r\n"),
      Post("Host: x\r\nContent-Length: 19\r\n") + "GET / HTTP/1.1\r\n\r\n",
      "POST /v1/casebases/hexapod/experiences/ HTTP/1.1\r\nContent-Length: 0\r\n\r\n",
      "POST //v1//casebases/../x/./query HTTP/1.1\r\nContent-Length: 0\r\n\r\n",
  };
  for (const std::string& bytes : inputs) {
    std::optional<ParsedRequest> ours = ParseWithScanner(bytes);
    std::optional<ParsedRequest> theirs = ParseWithCppHttplib(bytes);
    ASSERT_TRUE(ours.has_value()) << bytes;
    ASSERT_TRUE(theirs.has_value()) << bytes;
    EXPECT_EQ(ours->headers, theirs->headers) << bytes;
    EXPECT_EQ(ours->body, theirs->body) << bytes;
    EXPECT_EQ(ours->path, theirs->path) << bytes;
    EXPECT_EQ(ours->consumed, theirs->consumed) << bytes;
  }
}

}  // namespace
