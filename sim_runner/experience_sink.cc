#include "sim_runner/experience_sink.h"

#include <cerrno>
#include <cstring>

namespace bblib::sim {

Result<std::unique_ptr<StreamSink>> StreamSink::Open(const std::string& path) {
  if (path == "-") return std::unique_ptr<StreamSink>(new StreamSink(stdout, false));
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr)
    return Status(StatusCode::kUnavailable, "cannot open " + path + ": " + std::strerror(errno));
  return std::unique_ptr<StreamSink>(new StreamSink(f, true));
}

StreamSink::~StreamSink() {
  if (owned_) std::fclose(file_);
}

Status StreamSink::Write(const ExperienceRecord& record) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool first = defined_.insert(record.configuration).second;
  const std::string line = ExperienceBody(record, first) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size())
    return Status(StatusCode::kUnavailable, "cannot write experience " + record.experience_id);
  ++written_;
  return Status::Ok();
}

Status StreamSink::Flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::fflush(file_) != 0) return Status(StatusCode::kUnavailable, "cannot flush sink");
  return Status::Ok();
}

Status TeeSink::Write(const ExperienceRecord& record) {
  for (ExperienceSink* sink : sinks_) BBLIB_RETURN_IF_ERROR(sink->Write(record));
  return Status::Ok();
}

Status TeeSink::Flush() {
  for (ExperienceSink* sink : sinks_) BBLIB_RETURN_IF_ERROR(sink->Flush());
  return Status::Ok();
}

}  // namespace bblib::sim
