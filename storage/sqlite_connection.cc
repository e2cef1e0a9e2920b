#include "storage/sqlite_connection.h"

#include <cstring>
#include <utility>
#include <vector>

namespace bblib {

Status SqliteStatus(int rc, const std::string& message, const std::string& display) {
  int primary = rc & 0xff;
  switch (primary) {
    case SQLITE_OK:
    case SQLITE_ROW:
    case SQLITE_DONE:
      return Status::Ok();
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return DataLoss(display + " is corrupt or not a database (" + message + ")");
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status(StatusCode::kUnavailable,
                    display + " is busy (another writer holds it; try again): " +
                        sqlite3_errstr(rc));
    case SQLITE_CANTOPEN:
      return NotFound("cannot open " + display + " (" + sqlite3_errstr(rc) + ")");
    case SQLITE_READONLY:
      return FailedPrecondition(display + " is read-only (" + sqlite3_errstr(rc) + ")");
    case SQLITE_FULL:
      return Status(StatusCode::kUnavailable,
                    display + ": disk full (" + sqlite3_errstr(rc) + ")");
    case SQLITE_CONSTRAINT:
      return Internal(display + ": constraint failed (" + message + ")");
    default:
      return Internal(display + ": " + message);
  }
}

Statement::Statement(Statement&& other) noexcept
    : connection_(other.connection_),
      stmt_(other.stmt_),
      bind_error_(other.bind_error_),
      borrowed_text_(other.borrowed_text_) {
  other.stmt_ = nullptr;
}

Statement::~Statement() {
  // Every user binds every parameter, so only borrowed text (which may dangle) is cleared.
  if (stmt_ != nullptr) {
    sqlite3_reset(stmt_);
    if (borrowed_text_) sqlite3_clear_bindings(stmt_);
  }
}

Statement& Statement::Bind(int index, std::int64_t value) {
  if (bind_error_ == SQLITE_OK) bind_error_ = sqlite3_bind_int64(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  if (bind_error_ == SQLITE_OK) bind_error_ = sqlite3_bind_double(stmt_, index, value);
  return *this;
}

Statement& Statement::Bind(int index, std::string_view value) {
  if (bind_error_ == SQLITE_OK) {
    bind_error_ = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                                      SQLITE_UTF8);
  }
  return *this;
}

Statement& Statement::BindRef(int index, const std::string& value) {
  borrowed_text_ = true;
  if (bind_error_ == SQLITE_OK) {
    bind_error_ = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_STATIC,
                                      SQLITE_UTF8);
  }
  return *this;
}

Statement& Statement::BindBlobRef(int index, const std::string& value) {
  borrowed_text_ = true;
  if (bind_error_ == SQLITE_OK) {
    // A non-null pointer even for zero bytes: a zero-length BLOB, not NULL.
    bind_error_ = sqlite3_bind_blob64(stmt_, index, value.data(), value.size(), SQLITE_STATIC);
  }
  return *this;
}

std::string_view Statement::Blob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  int bytes = sqlite3_column_bytes(stmt_, column);
  if (data == nullptr || bytes <= 0) return {};
  return {static_cast<const char*>(data), static_cast<std::size_t>(bytes)};
}

Statement& Statement::BindNull(int index) {
  if (bind_error_ == SQLITE_OK) bind_error_ = sqlite3_bind_null(stmt_, index);
  return *this;
}

Result<bool> Statement::Step() {
  if (bind_error_ != SQLITE_OK) return connection_->Error(bind_error_);
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return connection_->Error(rc);
}

Status Statement::Run() {
  while (true) {
    Result<bool> row = Step();
    if (!row.ok()) return row.status();
    if (!*row) return Status::Ok();
  }
}

std::string Statement::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return "";
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
}

Result<std::unique_ptr<Connection>> Connection::Open(const std::string& path, int flags,
                                                     const std::string& display,
                                                     const char* vfs) {
  sqlite3* raw = nullptr;
  // One thread uses a connection at a time (thread-compatible), so SQLite's per-connection
  // mutex is not needed: SQLITE_OPEN_NOMUTEX.
  int rc = sqlite3_open_v2(path.c_str(), &raw, flags | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX,
                           vfs);
  SqliteHandle db(raw);  // owns the handle even when opening failed
  if (rc != SQLITE_OK) {
    std::string message = db ? sqlite3_errmsg(db.get()) : sqlite3_errstr(rc);
    return SqliteStatus(rc, message, display);
  }
  sqlite3_extended_result_codes(db.get(), 1);
  return std::unique_ptr<Connection>(new Connection(std::move(db), display));
}

Status Connection::Error(int rc) const {
  return SqliteStatus(rc, sqlite3_errmsg(db_.get()), display_);
}

Result<Statement> Connection::Prepare(const char* sql) {
  BBLIB_ASSIGN_OR_RETURN(sqlite3_stmt * stmt, Handle(sql));
  return Statement(this, stmt);
}

Result<sqlite3_stmt*> Connection::Handle(const char* sql) {
  auto found = cache_.find(sql);
  if (found == cache_.end() || std::strcmp(found->second.sql.c_str(), sql) != 0) {
    sqlite3_stmt* raw = nullptr;
    int rc = sqlite3_prepare_v3(db_.get(), sql, -1, SQLITE_PREPARE_PERSISTENT, &raw, nullptr);
    StatementHandle stmt(raw);
    if (rc != SQLITE_OK) return Error(rc);
    found = cache_.insert_or_assign(sql, Cached{sql, std::move(stmt)}).first;
  }
  // Statements are reset when their user lets go of them; one that an earlier user still holds
  // (finished, but not yet destroyed) is reset before reuse.
  sqlite3_reset(found->second.stmt.get());
  return found->second.stmt.get();
}

Status Connection::Exec(const std::string& sql) {
  char* raw_message = nullptr;
  int rc = sqlite3_exec(db_.get(), sql.c_str(), nullptr, nullptr, &raw_message);
  std::unique_ptr<char, decltype(&sqlite3_free)> message(raw_message, &sqlite3_free);
  if (rc != SQLITE_OK) {
    return SqliteStatus(rc, message ? message.get() : sqlite3_errstr(rc), display_);
  }
  return Status::Ok();
}

Result<std::vector<std::string>> Connection::QueryTexts(const std::string& sql) {
  sqlite3_stmt* raw = nullptr;
  int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
  StatementHandle stmt(raw);
  if (rc != SQLITE_OK) return Error(rc);
  std::vector<std::string> out;
  while ((rc = sqlite3_step(stmt.get())) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(stmt.get(), 0);
    out.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
  }
  if (rc != SQLITE_DONE) return Error(rc);
  return out;
}

Result<std::int64_t> Connection::QueryInt(const std::string& sql) {
  sqlite3_stmt* raw = nullptr;
  int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
  StatementHandle stmt(raw);
  if (rc != SQLITE_OK) return Error(rc);
  rc = sqlite3_step(stmt.get());
  if (rc == SQLITE_ROW) return static_cast<std::int64_t>(sqlite3_column_int64(stmt.get(), 0));
  if (rc == SQLITE_DONE) return std::int64_t{0};
  return Error(rc);
}

}  // namespace bblib
