#include "sim_runner/http_sink.h"

#include <thread>

#include "clients/cpp/client.h"

namespace bblib::sim {

Result<std::unique_ptr<HttpSink>> HttpSink::Open(const std::string& url, const std::string& token,
                                                 const std::string& casebase,
                                                 std::chrono::seconds patience) {
  client::ClientOptions options;
  options.url = url;
  options.token = token;
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<client::Client> c, client::Client::Create(options));
  BBLIB_ASSIGN_OR_RETURN(Schema schema, c->GetCaseBase(casebase));
  return std::unique_ptr<HttpSink>(
      new HttpSink(std::move(c), casebase, std::move(schema), patience));
}

HttpSink::HttpSink(std::unique_ptr<client::Client> client, std::string casebase, Schema schema,
                   std::chrono::seconds patience)
    : client_(std::move(client)),
      casebase_(std::move(casebase)),
      schema_(std::move(schema)),
      patience_(patience) {}

HttpSink::~HttpSink() = default;

Status HttpSink::Write(const ExperienceRecord& record) {
  std::lock_guard<std::mutex> lock(mutex_);
  bool first = defined_.count(record.configuration) == 0;
  if (first) {
    // A configuration the server already has (chosen by its query, or posted by an earlier
    // run) goes by name: an inline copy of another content would be a conflict.
    Result<ConfigurationSpec> known = client_->GetConfiguration(casebase_, record.configuration);
    if (known.ok()) {
      defined_.insert(record.configuration);
      first = false;
    }
  }
  const std::string body = ExperienceBody(record, first);
  const auto deadline = std::chrono::steady_clock::now() + patience_;
  for (;;) {
    Result<client::RecordResult> r = client_->RecordExperiencesJson(casebase_, schema_, body);
    if (r.ok()) {
      defined_.insert(record.configuration);
      stored_ += r->stored;
      duplicates_ += r->duplicates;
      return Status::Ok();
    }
    if (r.status().code() != StatusCode::kUnavailable ||
        std::chrono::steady_clock::now() >= deadline)
      return r.status().Prefixed("experience " + record.experience_id);
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

}  // namespace bblib::sim
