#include "storage/wal_checkpointer.h"

#include <pthread.h>

#include <cstdio>
#include <utility>

namespace bblib {

Result<std::unique_ptr<WalCheckpointer>> WalCheckpointer::Start(const std::string& path,
                                                                const char* vfs,
                                                                int bound_frames) {
  if (bound_frames <= 0) return InvalidArgument("the checkpoint bound must be positive");
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, vfs);
  if (rc != SQLITE_OK) {
    std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close_v2(db);
    return Status(StatusCode::kUnavailable,
                  "cannot open " + path + " for checkpoints: " + message);
  }
  std::unique_ptr<WalCheckpointer> checkpointer(new WalCheckpointer(db, bound_frames));
  checkpointer->path_ = path;
  checkpointer->thread_ = std::thread([raw = checkpointer.get()] { raw->Run(); });
  return checkpointer;
}

WalCheckpointer::~WalCheckpointer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  interrupted_.store(true, std::memory_order_release);
  // A pass in progress stops at its next page (SQLITE_INTERRUPT): on a slow disk a round can
  // take seconds, and the server's stop has 2 s. What it copied stays copied.
  sqlite3_interrupt(db_);
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  sqlite3_close_v2(db_);
}

void WalCheckpointer::Committed(sqlite3* writer, int wal_frames) {
  frames_.store(wal_frames, std::memory_order_relaxed);
  if (finish_.exchange(false, std::memory_order_acq_rel)) {
    // The thread copied all but a few frames: copy the rest here, between two transactions, so
    // that the next one writes the WAL over from its beginning.
    int rc = sqlite3_wal_checkpoint_v2(writer, "main", SQLITE_CHECKPOINT_PASSIVE, nullptr,
                                       nullptr);
    finishes_.fetch_add(1, std::memory_order_relaxed);
    if (rc != SQLITE_OK && rc != SQLITE_BUSY) Failed("finishing", rc, writer);
    running_.store(false, std::memory_order_release);
    return;
  }
  if (wal_frames < bound_ || running_.exchange(true, std::memory_order_acq_rel)) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = true;
  }
  wake_.notify_one();
}

void WalCheckpointer::Run() {
  (void)pthread_setname_np(pthread_self(), "bblib-ckpt");  // Linux allows 15 characters
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return requested_ || stopping_; });
    if (stopping_) break;
    requested_ = false;
    lock.unlock();
    // Each pass copies the frames the WAL held when it started; the writer goes on committing
    // meanwhile. Stop once what is left is small enough for the writer to copy in passing.
    bool handed_over = true;
    for (int pass = 0; pass < kMaxPasses; ++pass) {
      if (interrupted_.load(std::memory_order_acquire)) {
        handed_over = false;
        break;
      }
      int wal = 0;
      int copied = 0;
      int rc = sqlite3_wal_checkpoint_v2(db_, "main", SQLITE_CHECKPOINT_PASSIVE, &wal, &copied);
      passes_.fetch_add(1, std::memory_order_relaxed);
      if (rc == SQLITE_BUSY || interrupted_.load(std::memory_order_acquire)) {
        // Another checkpoint (the idle RESTART) is doing the work, or the store is closing.
        handed_over = false;
        break;
      }
      if (rc != SQLITE_OK) {
        Failed("running", rc, db_);
        handed_over = false;
        break;
      }
      if (frames_.load(std::memory_order_relaxed) - copied <= bound_ / 16) break;
    }
    // After kMaxPasses the writer copies whatever is still left (the WAL stays bounded when
    // commits outpace the copying).
    if (handed_over) {
      finish_.store(true, std::memory_order_release);
    } else {
      running_.store(false, std::memory_order_release);
    }
    lock.lock();
  }
}

void WalCheckpointer::Failed(const char* where, int rc, sqlite3* db) {
  failures_.fetch_add(1, std::memory_order_relaxed);
  if (!reported_.exchange(true)) {
    std::fprintf(stderr, "bblib: %s a checkpoint of %s failed (%s); the WAL grows until one "
                 "succeeds\n", where, path_.c_str(), rc == SQLITE_OK ? "?" : sqlite3_errmsg(db));
  }
}

}  // namespace bblib
