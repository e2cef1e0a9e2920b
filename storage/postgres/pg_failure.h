// The one place where libpqxx exceptions become Status values, with what PgStore should do
// about them, and the timeouts every connection gets (docs/postgresql.md, "Faults, timeouts and
// connections", has the table and the defaults). Pure functions; thread-safe.
#pragma once

#include <exception>
#include <string>

#include "core/status.h"

namespace bblib::pg {

// What to do about an exception thrown by libpqxx (or by code under a transaction).
struct Failure {
  Status status;
  bool retry = false;      // a transient conflict: run the transaction again
  bool reconnect = false;  // the connection is gone: reopen it (and retry once)
};

// Classifies `error`; messages name `display` (the location without its password) and are one
// line (libpq's multi-line texts are joined). Without `engine_text` (a server's store:
// OpenOptions::display_name) the failures a client can see (every kUnavailable) carry a fixed
// text instead of libpq's or the server's, which may name hosts, sockets, relations or SQL;
// kInternal (HTTP 500, logged, never shown) keeps it.
Failure Classify(std::exception_ptr error, const std::string& display, bool engine_text = true);

// Defaults for what the URL does not set (libpq parameters): connect_timeout (seconds, given),
// and TCP keepalives (idle 30 s, then 3 probes 10 s apart) with tcp_user_timeout 60 s, so that
// a database host that vanishes from the network fails the call within about a minute
// instead of TCP's retransmission time (about 15 minutes).
std::string WithConnectionDefaults(const std::string& url, int connect_timeout_s);

// The server-side statement timeout a connection gets when nothing set one (the URL's
// options=-c statement_timeout=..., PGOPTIONS, ALTER ROLE/DATABASE ... SET): 60 s. A
// statement running longer is cancelled by the server and the call is kUnavailable "busy".
inline constexpr int kDefaultStatementTimeoutMs = 60000;
// SQL to run on every new connection: sets statement_timeout to `ms` unless it is already
// non-zero (that is, unless the URL or the server's settings chose one).
std::string DefaultStatementTimeoutSql(int ms = kDefaultStatementTimeoutMs);

}  // namespace bblib::pg
