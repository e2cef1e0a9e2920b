#include "tests/server/httplib_reference.h"

#include <httplib.h>

#include <algorithm>
#include <cstring>

#include "server/plain_request.h"

namespace bblib::testing {

namespace {

// The input as a stream: reads take from it, writes are dropped.
class MemoryStream final : public httplib::Stream {
 public:
  explicit MemoryStream(std::string_view bytes) : bytes_(bytes) {}
  bool is_readable() const override { return pos_ < bytes_.size(); }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, bytes_.size() - pos_);
    std::memcpy(ptr, bytes_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char*, std::size_t size) override { return static_cast<ssize_t>(size); }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return 0; }
  std::size_t position() const { return pos_; }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

ParsedRequest Record(const httplib::Request& req) {
  ParsedRequest out;
  out.method = req.method;
  out.target = req.target;
  out.path = req.path;
  out.version = req.version;
  for (const auto& [name, value] : req.headers) {
    if (name == "REMOTE_ADDR" || name == "REMOTE_PORT" || name == "LOCAL_ADDR" ||
        name == "LOCAL_PORT") {
      continue;
    }
    out.headers.emplace_back(name, value);
  }
  return out;
}

class Reference final : public httplib::Server {
 public:
  Reference() {
    set_pre_routing_handler([this](const httplib::Request& req, httplib::Response&) {
      pending_ = Record(req);
      return HandlerResponse::Unhandled;
    });
    auto handler = [this](const httplib::Request& req, httplib::Response& res) {
      if (pending_) {
        pending_->body = req.body;
        pending_->params.assign(req.params.begin(), req.params.end());
        parsed_ = std::move(pending_);
      }
      res.status = 200;
    };
    Get(".*", handler);
    Post(".*", handler);
    Put(".*", handler);
    Delete(".*", handler);
    Patch(".*", handler);
    Options(".*", handler);
  }

  std::optional<ParsedRequest> Parse(std::string_view bytes) {
    pending_.reset();
    parsed_.reset();
    MemoryStream stream(bytes);
    bool closed = false;
    (void)process_request(stream, false, closed, nullptr);
    if (parsed_) parsed_->consumed = stream.position();
    return std::move(parsed_);
  }

 private:
  std::optional<ParsedRequest> pending_, parsed_;
};

}  // namespace

std::optional<ParsedRequest> ParseWithCppHttplib(std::string_view bytes) {
  static thread_local Reference reference;
  return reference.Parse(bytes);
}

std::optional<ParsedRequest> ParseWithScanner(std::string_view bytes) {
  std::optional<PlainRequestView> view = ScanPlainRequest(bytes);
  if (!view || !view->complete()) return std::nullopt;
  httplib::Request req;
  FillPlainRequest(*view, req);
  ParsedRequest out = Record(req);
  out.body = std::string(view->body);
  out.consumed = view->head_size + view->content_length;
  return out;
}

}  // namespace bblib::testing
