// Test helpers for `bblib serve` on a PostgreSQL library: the server of this build as a child
// process (ServeProcess, tests/testing/serve_process.h, whose (db, log_file, extra) form the
// fault tests use), `bblib` run to completion, and a few HTTP checks shared by the fault tests
// (the cluster's stop and start commands are PgRestartCommands() in store_fixtures.h). The
// checks are pure.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tests/testing/serve_process.h"

namespace bblib::testing {

// `url` (postgresql://...) with one more query parameter `key=value` (already encoded).
std::string WithUrlParameter(const std::string& url, const std::string& key,
                             const std::string& value);

// Runs `bblib ARGS...` to completion with stdout and stderr captured (together) and a time
// limit; returns the exit status (minus the signal's number when a signal ended it, -1 when the
// time limit did) and the output.
std::pair<int, std::string> RunBblib(const std::vector<std::string>& args, double limit_s);

// Why an HTTP answer is not a clean "database unavailable" failure: status 503, a Retry-After
// header of whole seconds >= 1, the standard error body ({"error": {"code": "unavailable",
// "message", "details"}}) with no internal text. Empty when it is one.
std::string UncleanUnavailable(int status, const std::string& retry_after, const std::string& body);

}  // namespace bblib::testing
