// The one place where libpqxx exceptions become Status values, with what PgStore should do
// about them (docs/postgresql.md has the table). Pure functions; thread-safe.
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

// Classifies `error`; messages name `display` (the location without its password).
Failure Classify(std::exception_ptr error, const std::string& display);

}  // namespace bblib::pg
