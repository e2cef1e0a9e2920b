#include "storage/postgres/pg_failure.h"

#include <pqxx/pqxx>

namespace bblib::pg {

namespace {

bool IsConnectionState(const std::string& state) {
  // Class 08 (connection exception), 57P01..57P03 (shutdown, crash, cannot connect now).
  return state.rfind("08", 0) == 0 || state == "57P01" || state == "57P02" || state == "57P03";
}

}  // namespace

// The one place where libpqxx exceptions become Status values.
Failure Classify(std::exception_ptr error, const std::string& display) {
  try {
    std::rethrow_exception(error);
  } catch (const pqxx::broken_connection& e) {
    return {Status(StatusCode::kUnavailable, display + " is unreachable: " + e.what()), true,
            true};
  } catch (const pqxx::in_doubt_error& e) {
    return {Status(StatusCode::kUnavailable,
                   display + ": the connection broke during a commit, whose outcome is "
                             "unknown; sending the same experiences again is safe (" +
                       e.what() + ")"),
            false, true};
  } catch (const pqxx::serialization_failure& e) {
    return {Status(StatusCode::kUnavailable, display + ": serialization failure: " + e.what()),
            true, false};
  } catch (const pqxx::deadlock_detected& e) {
    return {Status(StatusCode::kUnavailable, display + ": deadlock: " + e.what()), true, false};
  } catch (const pqxx::statement_completion_unknown& e) {
    return {Status(StatusCode::kUnavailable, display + ": " + e.what()), false, true};
  } catch (const pqxx::sql_error& e) {
    const std::string& state = e.sqlstate();
    if (state == "40001" || state == "40P01") {
      return {Status(StatusCode::kUnavailable, display + ": " + e.what()), true, false};
    }
    if (IsConnectionState(state)) {
      return {Status(StatusCode::kUnavailable, display + " is unreachable: " + e.what()), true,
              true};
    }
    if (state == "55P03" || state == "57014") {  // lock_timeout, statement_timeout
      return {Status(StatusCode::kUnavailable, display + " is busy: " + e.what()), false, false};
    }
    return {Internal(display + ": " + e.what()).With("sqlstate", state), false, false};
  } catch (const pqxx::failure& e) {
    return {Status(StatusCode::kUnavailable, display + ": " + e.what()), false, true};
  } catch (const std::exception& e) {
    return {Internal(display + ": " + e.what()), false, false};
  }
  return {Internal(display + ": unknown exception"), false, false};
}

}  // namespace bblib::pg
