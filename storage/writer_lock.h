// The library's writer lock: an exclusive flock(2) on `<db>.lock` held for the lifetime of the
// object, with the holder's pid written into the file so a refused opener can name it. flock
// locks belong to the open file description, so a second WriterLock in the same process is
// refused too. The lock file is left in place on release (removing it would race with the next
// opener). Thread-compatible; the lock is released by the destructor (or the process's death).
#pragma once

#include <memory>
#include <string>

#include "core/status.h"

namespace bblib {

class WriterLock {
 public:
  // kFailedPrecondition "<db> is held by a running bblib server (pid N); use --server URL"
  // when another holder has it; kInternal when the lock file cannot be created.
  static Result<std::unique_ptr<WriterLock>> Acquire(const std::string& db_path);
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

 private:
  explicit WriterLock(int fd) : fd_(fd) {}
  int fd_;
};

}  // namespace bblib
