#include "storage/transaction.h"

#include <utility>

namespace bblib {

Result<WriteScope> WriteScope::Begin(Connection* connection) {
  if (!connection->InTransaction()) {
    BBLIB_RETURN_IF_ERROR(connection->Exec("BEGIN IMMEDIATE"));
    return WriteScope(connection, "");
  }
  std::string name = "bblib_sp" + std::to_string(++connection->savepoint_depth);
  Status status = connection->Exec("SAVEPOINT " + name);
  if (!status.ok()) {
    --connection->savepoint_depth;
    return status;
  }
  return WriteScope(connection, name);
}

WriteScope::WriteScope(WriteScope&& other) noexcept
    : connection_(other.connection_), savepoint_(std::move(other.savepoint_)), done_(other.done_) {
  other.done_ = true;
}

WriteScope::~WriteScope() {
  if (!done_) Rollback();
}

Status WriteScope::Commit() {
  if (done_) return Internal("transaction already finished");
  Status status = connection_->Exec(nested() ? "RELEASE " + savepoint_ : "COMMIT");
  if (!status.ok()) {
    Rollback();
    return status;
  }
  if (nested()) --connection_->savepoint_depth;
  done_ = true;
  return Status::Ok();
}

void WriteScope::Rollback() {
  done_ = true;
  ++connection_->rollbacks;
  if (nested()) {
    // ROLLBACK TO keeps the savepoint open; RELEASE then removes it.
    (void)connection_->Exec("ROLLBACK TO " + savepoint_);
    (void)connection_->Exec("RELEASE " + savepoint_);
    --connection_->savepoint_depth;
  } else if (connection_->InTransaction()) {
    (void)connection_->Exec("ROLLBACK");
  }
}

Result<ReadScope> ReadScope::Begin(Connection* connection) {
  if (connection->InTransaction()) return ReadScope(connection, false);
  BBLIB_RETURN_IF_ERROR(connection->Exec("BEGIN DEFERRED"));
  return ReadScope(connection, true);
}

ReadScope::ReadScope(ReadScope&& other) noexcept
    : connection_(other.connection_), owns_(other.owns_) {
  other.owns_ = false;
}

ReadScope::~ReadScope() {
  if (owns_ && connection_->InTransaction()) (void)connection_->Exec("COMMIT");
}

}  // namespace bblib
