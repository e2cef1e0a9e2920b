#include "storage/transaction.h"

#include <utility>

namespace bblib {

namespace {

// Transaction control runs once or twice per operation of a group commit, so its statements
// are prepared once (Connection's cache, keyed by these literals) instead of parsed by
// sqlite3_exec on every call. Savepoints deeper than the tables fall back to Exec.
constexpr int kCachedDepths = 8;
constexpr const char* kSavepoint[kCachedDepths] = {
    "SAVEPOINT bblib_sp1", "SAVEPOINT bblib_sp2", "SAVEPOINT bblib_sp3", "SAVEPOINT bblib_sp4",
    "SAVEPOINT bblib_sp5", "SAVEPOINT bblib_sp6", "SAVEPOINT bblib_sp7", "SAVEPOINT bblib_sp8"};
constexpr const char* kRelease[kCachedDepths] = {
    "RELEASE bblib_sp1", "RELEASE bblib_sp2", "RELEASE bblib_sp3", "RELEASE bblib_sp4",
    "RELEASE bblib_sp5", "RELEASE bblib_sp6", "RELEASE bblib_sp7", "RELEASE bblib_sp8"};
constexpr const char* kRollbackTo[kCachedDepths] = {
    "ROLLBACK TO bblib_sp1", "ROLLBACK TO bblib_sp2", "ROLLBACK TO bblib_sp3",
    "ROLLBACK TO bblib_sp4", "ROLLBACK TO bblib_sp5", "ROLLBACK TO bblib_sp6",
    "ROLLBACK TO bblib_sp7", "ROLLBACK TO bblib_sp8"};

Status RunCached(Connection* connection, const char* sql) {
  BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql));
  return stmt.Run();
}

// `table[depth - 1]` when cached, else `verb` + the savepoint's name through Exec.
Status RunAtDepth(Connection* connection, const char* const* table, int depth,
                  const std::string& verb, const std::string& name) {
  if (depth >= 1 && depth <= kCachedDepths) return RunCached(connection, table[depth - 1]);
  return connection->Exec(verb + name);
}

}  // namespace

Result<WriteScope> WriteScope::Begin(Connection* connection) {
  if (!connection->InTransaction()) {
    BBLIB_RETURN_IF_ERROR(RunCached(connection, "BEGIN IMMEDIATE"));
    return WriteScope(connection, "", 0);
  }
  int depth = ++connection->savepoint_depth;
  std::string name = "bblib_sp" + std::to_string(depth);
  Status status = RunAtDepth(connection, kSavepoint, depth, "SAVEPOINT ", name);
  if (!status.ok()) {
    --connection->savepoint_depth;
    return status;
  }
  return WriteScope(connection, std::move(name), depth);
}

WriteScope::WriteScope(WriteScope&& other) noexcept
    : connection_(other.connection_),
      savepoint_(std::move(other.savepoint_)),
      depth_(other.depth_),
      done_(other.done_) {
  other.done_ = true;
}

WriteScope::~WriteScope() {
  if (!done_) Rollback();
}

Status WriteScope::Commit() {
  if (done_) return Internal("transaction already finished");
  Status status = nested() ? RunAtDepth(connection_, kRelease, depth_, "RELEASE ", savepoint_)
                           : RunCached(connection_, "COMMIT");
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
    (void)RunAtDepth(connection_, kRollbackTo, depth_, "ROLLBACK TO ", savepoint_);
    (void)RunAtDepth(connection_, kRelease, depth_, "RELEASE ", savepoint_);
    --connection_->savepoint_depth;
  } else if (connection_->InTransaction()) {
    (void)RunCached(connection_, "ROLLBACK");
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
