// Status and Result<T>: errors as values across component boundaries (after leveldb's Status).
// A Status carries a code, a human-readable message and details naming what was wrong (for
// example {"field": "/state/slope_x"} or {"file": "a.yml", "line": "3"}). Thread-compatible.
#pragma once

#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace bblib {

enum class StatusCode {
  kOk,
  kInvalidArgument,     // malformed input, wrong types, non-finite numbers (HTTP 400)
  kUnprocessable,       // well-formed but breaks the schema or names unknown things (422)
  kNotFound,            // a named resource does not exist (404)
  kConflict,            // a known name or id with other content (409)
  kFailedPrecondition,  // the operation cannot run in this state: locked, newer schema (409/503)
  kDataLoss,            // a corrupt or foreign database file
  kTooLarge,            // a body or batch over its cap (413)
  kUnavailable,         // a backend that is not reachable now (503)
  kInternal,            // a bug or an unexpected failure of a library call (500)
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message,
         std::map<std::string, std::string> details = {})
      : code_(code), message_(std::move(message)), details_(std::move(details)) {}

  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const std::map<std::string, std::string>& details() const { return details_; }

  // Returns a copy with `key` set in the details (an existing key is kept).
  Status With(const std::string& key, const std::string& value) const;
  // Returns a copy whose message is prefixed by `context + ": "`.
  Status Prefixed(const std::string& context) const;

  // "unprocessable: unknown feature 'x' (field=/state/x)".
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::map<std::string, std::string> details_;
};

Status InvalidArgument(std::string message, std::string field = "");
Status Unprocessable(std::string message, std::string field = "");
Status NotFound(std::string message);
Status Conflict(std::string message);
Status FailedPrecondition(std::string message);
Status DataLoss(std::string message);
Status Internal(std::string message);

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status status) : value_(std::move(status)) {  // NOLINT: implicit by design
    if (std::get<Status>(value_).ok()) std::abort();   // a Result needs a value or an error
  }

  bool ok() const { return std::holds_alternative<T>(value_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(value_);
  }
  T& value() & { return std::get<T>(value_); }
  const T& value() const& { return std::get<T>(value_); }
  T&& value() && { return std::get<T>(std::move(value_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> value_;
};

}  // namespace bblib

// Returns early with the Status of an expression that is not ok.
#define BBLIB_RETURN_IF_ERROR(expr)          \
  do {                                       \
    ::bblib::Status bblib_status_ = (expr);  \
    if (!bblib_status_.ok()) return bblib_status_; \
  } while (0)

#define BBLIB_CONCAT_INNER(a, b) a##b
#define BBLIB_CONCAT(a, b) BBLIB_CONCAT_INNER(a, b)
// Declares `lhs` from a Result expression or returns its Status.
#define BBLIB_ASSIGN_OR_RETURN(lhs, expr) \
  BBLIB_ASSIGN_OR_RETURN_IMPL(BBLIB_CONCAT(bblib_result_, __LINE__), lhs, expr)
#define BBLIB_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                \
  if (!tmp.ok()) return tmp.status();               \
  lhs = std::move(tmp).value()
