// Where a runner's experiences go: an interface with one call per step cycle, so that an HTTP
// sink (POST /v1/casebases/{cb}/experiences through clients/cpp, retrying with the same
// experience_id) can be dropped in later. StreamSink writes each experience's POST body as
// one JSON line to a file or stdout; a configuration is sent inline the first time the sink
// sees its name. Thread-safe (several simulations may share a sink).
#pragma once

#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "core/status.h"
#include "sim_runner/experience_json.h"

namespace bblib::sim {

class ExperienceSink {
 public:
  virtual ~ExperienceSink() = default;
  // Records one experience; a failure is reported, never thrown.
  virtual Status Write(const ExperienceRecord& record) = 0;
  // Makes everything written so far durable.
  virtual Status Flush() = 0;
};

class StreamSink : public ExperienceSink {
 public:
  // Writes to `path` ("-" for stdout), truncating it.
  static Result<std::unique_ptr<StreamSink>> Open(const std::string& path);
  ~StreamSink() override;

  Status Write(const ExperienceRecord& record) override;
  Status Flush() override;
  int written() const { return written_; }

 private:
  StreamSink(std::FILE* file, bool owned) : file_(file), owned_(owned) {}

  std::mutex mutex_;
  std::FILE* file_;
  bool owned_;
  std::set<std::string> defined_;
  int written_ = 0;
};

// Writes every experience to each of its sinks in order (not owned; they outlive it); the first
// error stops and is returned. Thread-safe as its sinks are.
class TeeSink : public ExperienceSink {
 public:
  explicit TeeSink(std::vector<ExperienceSink*> sinks) : sinks_(std::move(sinks)) {}
  Status Write(const ExperienceRecord& record) override;
  Status Flush() override;

 private:
  std::vector<ExperienceSink*> sinks_;
};

}  // namespace bblib::sim
