// Scoped transactions. A WriteScope opens `BEGIN IMMEDIATE` on a connection without an open
// transaction, or a SAVEPOINT inside one (so store methods called from WriteBatch nest), and
// rolls back unless committed (its statements are prepared once per connection). A ReadScope
// gives a consistent snapshot for multi-statement reads (BEGIN DEFERRED, or nothing inside an
// open transaction).
//
// Ownership: borrows the connection, which must outlive the scope. Thread-compatible. Every
// rollback increments Connection::rollbacks, so caches can notice that rows they hold are gone.
#pragma once

#include <string>

#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

class WriteScope {
 public:
  static Result<WriteScope> Begin(Connection* connection);
  WriteScope(WriteScope&& other) noexcept;
  WriteScope& operator=(WriteScope&&) = delete;
  WriteScope(const WriteScope&) = delete;
  ~WriteScope();

  // COMMIT (or RELEASE of the savepoint). On failure the scope is rolled back.
  Status Commit();
  bool nested() const { return !savepoint_.empty(); }

 private:
  WriteScope(Connection* connection, std::string savepoint, int depth)
      : connection_(connection), savepoint_(std::move(savepoint)), depth_(depth) {}
  void Rollback();

  Connection* connection_;
  std::string savepoint_;  // empty: the outermost BEGIN IMMEDIATE
  int depth_ = 0;          // the savepoint's depth (its name's number); 0 for the outermost
  bool done_ = false;
};

class ReadScope {
 public:
  static Result<ReadScope> Begin(Connection* connection);
  ReadScope(ReadScope&& other) noexcept;
  ReadScope& operator=(ReadScope&&) = delete;
  ReadScope(const ReadScope&) = delete;
  ~ReadScope();

 private:
  ReadScope(Connection* connection, bool owns) : connection_(connection), owns_(owns) {}
  Connection* connection_;
  bool owns_;
};

}  // namespace bblib
