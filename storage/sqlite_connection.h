// RAII wrappers over the SQLite C API: a Connection owns one sqlite3* and a cache of prepared
// statements; a Statement is a borrowed cached statement that is reset when it goes out of
// scope. Values are only ever bound, never formatted into SQL.
//
// Ownership: every C handle sits in a unique_ptr with its deleter. Thread-compatible: one
// thread uses a connection at a time. Failures come back as Status (kDataLoss for corrupt or
// non-database files, kUnavailable for a busy database, kInternal otherwise), never as SQL.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <unordered_map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace bblib {

struct SqliteCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
struct SqliteFinalizer {
  void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};
using SqliteHandle = std::unique_ptr<sqlite3, SqliteCloser>;
using StatementHandle = std::unique_ptr<sqlite3_stmt, SqliteFinalizer>;

class Connection;

// A cached statement in use; resets itself (and clears its bindings) on destruction.
class Statement {
 public:
  Statement(Connection* connection, sqlite3_stmt* stmt) : connection_(connection), stmt_(stmt) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  ~Statement();

  // Binds by 1-based index; returns *this for chaining.
  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view value);  // copies the text
  // Binds without copying: `value` must stay alive until the statement is reset (lvalues only).
  Statement& BindRef(int index, const std::string& value);
  Statement& BindRef(int index, const std::string&& value) = delete;
  // A BLOB without copying `value` (as BindRef: alive until the statement is reset).
  Statement& BindBlobRef(int index, const std::string& value);
  Statement& BindBlobRef(int index, const std::string&& value) = delete;
  Statement& BindNull(int index);

  // Steps once: true when a row is available, false when done.
  Result<bool> Step();
  // Steps to the end (statements without rows).
  Status Run();

  std::int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }
  double Double(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string Text(int column) const;
  // The column as bytes (a BLOB, or text), valid until the next Step or the reset.
  std::string_view Blob(int column) const;
  bool IsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

 private:
  Status BindStatus(int rc);

  Connection* connection_;
  sqlite3_stmt* stmt_;
  int bind_error_ = SQLITE_OK;
  bool borrowed_text_ = false;  // BindRef was used: clear the bindings on release
};

class Connection {
 public:
  // Opens `path` with sqlite3_open_v2 `flags` (SQLITE_OPEN_URI is added) and the VFS named
  // `vfs` (null: the default); `display` names the file in messages.
  static Result<std::unique_ptr<Connection>> Open(const std::string& path, int flags,
                                                  const std::string& display,
                                                  const char* vfs = nullptr);

  sqlite3* get() const { return db_.get(); }
  const std::string& display() const { return display_; }
  // Names the library `display` in the messages from now on (OpenOptions::display_name).
  void set_display(std::string display) { display_ = std::move(display); }

  // A cached prepared statement for `sql` (prepared on first use). The cache is keyed by the
  // text's address (SQL is written as literals) and checks the text on every hit, so a reused
  // buffer with other text is prepared anew.
  Result<Statement> Prepare(const char* sql);
  // The cached handle itself, for hot loops that wrap it in a Statement per row
  // (`Statement(connection, handle)`) without a cache lookup. At most one Statement may wrap a
  // handle at a time.
  Result<sqlite3_stmt*> Handle(const char* sql);
  // Runs SQL text without values (pragmas, migrations, transaction control).
  Status Exec(const std::string& sql);
  // The first column of the first row of `sql` as integer (pragmas such as user_version).
  Result<std::int64_t> QueryInt(const std::string& sql);
  // The first column of every row as text (pragmas such as quick_check).
  Result<std::vector<std::string>> QueryTexts(const std::string& sql);

  std::int64_t LastInsertId() const { return sqlite3_last_insert_rowid(db_.get()); }
  bool InTransaction() const { return sqlite3_get_autocommit(db_.get()) == 0; }

  // Savepoint depth and rollback counter, kept by transaction.h (caches compare the counter).
  int savepoint_depth = 0;
  std::int64_t rollbacks = 0;

  // Converts an SQLite result code into a Status naming the file.
  Status Error(int rc) const;

 private:
  Connection(SqliteHandle db, std::string display)
      : db_(std::move(db)), display_(std::move(display)) {}

  SqliteHandle db_;
  std::string display_;
  struct Cached {
    std::string sql;
    StatementHandle stmt;
  };
  std::unordered_map<const char*, Cached> cache_;
};

// Converts an SQLite result code with its message into a Status naming `display`. The codes
// a client can see (busy or locked, cannot open, read-only, full: not HTTP 500) carry SQLite's
// fixed text for the code (sqlite3_errstr: no path, table or SQL) instead of `message`.
Status SqliteStatus(int rc, const std::string& message, const std::string& display);

}  // namespace bblib
