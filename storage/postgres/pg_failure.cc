#include "storage/postgres/pg_failure.h"

#include <pqxx/pqxx>

namespace bblib::pg {

namespace {

// `text` on one line: libpq's messages end with a newline and continue on tab-indented lines.
std::string OneLine(const char* text) {
  std::string out;
  bool space = false;
  for (const char* c = text; *c != '\0'; ++c) {
    if (*c == '\n' || *c == '\r' || *c == '\t' || *c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out.push_back(' ');
    space = false;
    out.push_back(*c);
  }
  return out;
}

bool IsConnectionState(const std::string& state) {
  // Class 08 (connection exception), 57P01..57P03 (shutdown, crash, cannot connect now).
  return state.rfind("08", 0) == 0 || state == "57P01" || state == "57P02" || state == "57P03";
}

}  // namespace

// The one place where libpqxx exceptions become Status values.
Failure Classify(std::exception_ptr error, const std::string& display, bool engine_text) {
  // The engine's text on one line, or `fixed` when it must not reach a client.
  auto text = [engine_text](const char* what, const std::string& fixed) {
    return engine_text ? OneLine(what) : fixed;
  };
  try {
    std::rethrow_exception(error);
  } catch (const pqxx::broken_connection& e) {
    return {Status(StatusCode::kUnavailable,
                   display + " is unreachable: " +
                       text(e.what(), "the connection to its database failed; try again")),
            true, true};
  } catch (const pqxx::in_doubt_error& e) {
    return {Status(StatusCode::kUnavailable,
                   display +
                       ": the connection broke during a commit, whose outcome is "
                       "unknown; sending the same experiences again is safe" +
                       (engine_text ? " (" + OneLine(e.what()) + ")" : std::string())),
            false, true};
  } catch (const pqxx::serialization_failure& e) {
    return {Status(StatusCode::kUnavailable,
                   display + ": serialization failure: " +
                       text(e.what(), "a concurrent write conflicted; try again")),
            true, false};
  } catch (const pqxx::deadlock_detected& e) {
    return {Status(StatusCode::kUnavailable,
                   display + ": deadlock: " +
                       text(e.what(), "a concurrent write conflicted; try again")),
            true, false};
  } catch (const pqxx::statement_completion_unknown& e) {
    return {Status(StatusCode::kUnavailable,
                   display + ": " +
                       text(e.what(), "the connection broke during a statement, whose outcome "
                                      "is unknown; try again")),
            false, true};
  } catch (const pqxx::sql_error& e) {
    const std::string& state = e.sqlstate();
    if (state == "40001" || state == "40P01") {
      return {Status(StatusCode::kUnavailable,
                     display + ": " +
                         text(e.what(), "a concurrent write conflicted (SQLSTATE " + state +
                                            "); try again")),
              true, false};
    }
    if (IsConnectionState(state)) {
      return {Status(StatusCode::kUnavailable,
                     display + " is unreachable: " +
                         text(e.what(), "its database server is not accepting connections "
                                        "(SQLSTATE " + state + "); try again")),
              true, true};
    }
    if (state == "55P03" || state == "57014") {  // lock_timeout, statement_timeout
      return {Status(StatusCode::kUnavailable,
                     display + " is busy: " +
                         text(e.what(), std::string(state == "55P03" ? "a lock" : "a statement") +
                                            " timed out; try again")),
              false, false};
    }
    return {Internal(display + ": " + OneLine(e.what())).With("sqlstate", state), false, false};
  } catch (const pqxx::failure& e) {
    return {Status(StatusCode::kUnavailable,
                   display + ": " + text(e.what(), "the database connection failed; try again")),
            false, true};
  } catch (const std::exception& e) {
    return {Internal(display + ": " + OneLine(e.what())), false, false};
  }
  return {Internal(display + ": unknown exception"), false, false};
}

std::string WithConnectionDefaults(const std::string& url, int connect_timeout_s) {
  std::string out = url;
  auto add = [&](const std::string& key, const std::string& value) {
    if (out.find(key + "=") != std::string::npos) return;  // the URL names its own
    out += (out.find('?') == std::string::npos ? "?" : "&") + key + "=" + value;
  };
  add("connect_timeout", std::to_string(connect_timeout_s));
  add("keepalives_idle", "30");
  add("keepalives_interval", "10");
  add("keepalives_count", "3");
  add("tcp_user_timeout", "60000");
  return out;
}

std::string DefaultStatementTimeoutSql(int ms) {
  return "SELECT set_config('statement_timeout', '" + std::to_string(ms) +
         "', false) WHERE current_setting('statement_timeout') IN ('0', '0ms')";
}

}  // namespace bblib::pg
