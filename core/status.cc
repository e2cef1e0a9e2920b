#include "core/status.h"

namespace bblib {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid_argument";
    case StatusCode::kUnprocessable: return "unprocessable";
    case StatusCode::kNotFound: return "not_found";
    case StatusCode::kConflict: return "conflict";
    case StatusCode::kFailedPrecondition: return "failed_precondition";
    case StatusCode::kDataLoss: return "data_loss";
    case StatusCode::kTooLarge: return "too_large";
    case StatusCode::kUnavailable: return "unavailable";
    case StatusCode::kInternal: return "internal";
  }
  return "unknown";
}

Status Status::With(const std::string& key, const std::string& value) const {
  Status copy = *this;
  copy.details_.emplace(key, value);
  return copy;
}

Status Status::Prefixed(const std::string& context) const {
  if (ok()) return *this;
  Status copy = *this;
  copy.message_ = context + ": " + message_;
  return copy;
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  std::string out = message_;
  if (!details_.empty()) {
    out += " (";
    bool first = true;
    for (const auto& [key, value] : details_) {
      if (!first) out += ", ";
      first = false;
      out += key + "=" + value;
    }
    out += ")";
  }
  return out;
}

static Status WithField(StatusCode code, std::string message, std::string field) {
  Status status(code, std::move(message));
  if (!field.empty()) status = status.With("field", field);
  return status;
}

Status InvalidArgument(std::string message, std::string field) {
  return WithField(StatusCode::kInvalidArgument, std::move(message), std::move(field));
}
Status Unprocessable(std::string message, std::string field) {
  return WithField(StatusCode::kUnprocessable, std::move(message), std::move(field));
}
Status NotFound(std::string message) { return {StatusCode::kNotFound, std::move(message)}; }
Status Conflict(std::string message) { return {StatusCode::kConflict, std::move(message)}; }
Status FailedPrecondition(std::string message) {
  return {StatusCode::kFailedPrecondition, std::move(message)};
}
Status DataLoss(std::string message) { return {StatusCode::kDataLoss, std::move(message)}; }
Status Internal(std::string message) { return {StatusCode::kInternal, std::move(message)}; }

}  // namespace bblib
