// An ExperienceSink that posts each experience to a bblib server (POST
// /v1/casebases/{cb}/experiences through clients/cpp). Every post carries the experience's
// deterministic experience_id, so a retry is a duplicate on the server, never a second
// experience: a post that fails with kUnavailable (the server restarting, a dropped connection)
// is retried with the same body for up to `patience`, after the client's own retries. A
// configuration the server does not have yet goes inline the first time this sink posts it. Built
// only when clients/cpp is. Thread-safe (one client, used under a lock).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "core/schema.h"
#include "sim_runner/experience_sink.h"

namespace bblib::client {
class Client;
}

namespace bblib::sim {

class HttpSink : public ExperienceSink {
 public:
  // Connects to `url` and reads the case base's schema (which must exist).
  static Result<std::unique_ptr<HttpSink>> Open(
      const std::string& url, const std::string& token, const std::string& casebase = "hexapod",
      std::chrono::seconds patience = std::chrono::seconds(60));
  ~HttpSink() override;

  Status Write(const ExperienceRecord& record) override;
  Status Flush() override { return Status::Ok(); }  // every post is acknowledged when committed
  long stored() const { return stored_.load(); }
  long duplicates() const { return duplicates_.load(); }

 private:
  HttpSink(std::unique_ptr<client::Client> client, std::string casebase, Schema schema,
           std::chrono::seconds patience);

  std::mutex mutex_;
  std::unique_ptr<client::Client> client_;
  std::string casebase_;
  Schema schema_;
  std::chrono::seconds patience_;
  std::set<std::string> defined_;
  std::atomic<long> stored_{0}, duplicates_{0};
};

}  // namespace bblib::sim
