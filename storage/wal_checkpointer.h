// WalCheckpointer: moves a library's WAL into its database file on a thread of its own, so that
// the writer's commits never wait for a large checkpoint.
//
// Why: SQLite's automatic checkpoint runs inside the COMMIT that takes the WAL past the bound
// (16 384 frames, about 33 MiB at 2 KiB pages): it copies every page into the database file
// and syncs that file, and the writer, with every write queued behind it, waits. On this
// machine a server under load stalled 10-20 ms every ~0.36 s (40 ms with synchronous NORMAL);
// on a robot's SD card the same 33 MiB take seconds (docs/storage_format.md, "Checkpoints off
// the writer").
//
// How (SQLite's WAL: a PASSIVE checkpoint on another connection runs concurrently with the
// writer and with readers; only restarting the WAL at its beginning needs a moment when every
// frame is in the database file):
// - The writer's connection has no automatic checkpoint; its WAL hook (sqlite3_wal_hook, run
//   after each commit on the writer thread) calls Committed() with the WAL's frame count.
// - Past the bound, Committed() wakes this thread, which runs PASSIVE checkpoints on its own
//   connection: one pass copies what the WAL held when it started, the next what the writer
//   committed meanwhile, and so on (at most kMaxPasses) until what is left is at most
//   bound / 16 frames.
// - The writer's next Committed() then finishes: a PASSIVE checkpoint on the writer's own
//   connection copies those few frames (a short stall instead of a long one), and the next
//   transaction writes the WAL over from its beginning (journal_size_limit keeps the file at
//   the bound).
// A reader holding an old snapshot keeps frames from being copied, as before; the WAL then
// grows until the reader ends. Durability is SQLite's: a checkpoint syncs the WAL before it
// copies and the database file before it records the copy.
//
// Ownership: owned by the SqliteStore whose writer connection it serves, and stopped (thread
// joined, connection closed) before that connection closes. Thread-safety: Committed() is for
// the writer thread; the counters may be read from any thread. A failing checkpoint is not an
// error of any write: it is counted, reported on stderr once, and tried again at the bound.
#pragma once

#include <sqlite3.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/status.h"

namespace bblib {

class WalCheckpointer {
 public:
  static constexpr int kMaxPasses = 4;

  // Opens its own read-write connection to `path` (through `vfs`, the writer's VFS; null for
  // the default) and starts the thread. `bound_frames` > 0.
  static Result<std::unique_ptr<WalCheckpointer>> Start(const std::string& path,
                                                        const char* vfs, int bound_frames);
  ~WalCheckpointer();  // stops the thread and closes its connection
  WalCheckpointer(const WalCheckpointer&) = delete;
  WalCheckpointer& operator=(const WalCheckpointer&) = delete;

  // The writer committed and its WAL now holds `wal_frames` frames; `writer` is its connection
  // (outside any transaction: SQLite's WAL hook). Wakes the thread past the bound, or finishes
  // a checkpoint the thread has brought close to the end.
  void Committed(sqlite3* writer, int wal_frames);

  // For tests and /metrics: passes run by the thread, finishes run by the writer, failures.
  std::uint64_t passes() const { return passes_.load(); }
  std::uint64_t finishes() const { return finishes_.load(); }
  std::uint64_t failures() const { return failures_.load(); }

 private:
  WalCheckpointer(sqlite3* db, int bound_frames) : db_(db), bound_(bound_frames) {}
  void Run();
  void Failed(const char* where, int rc, sqlite3* db);

  sqlite3* db_;  // the thread's connection
  std::string path_;  // for messages
  const int bound_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool requested_ = false;  // under mutex_
  bool stopping_ = false;   // under mutex_
  std::atomic<bool> running_{false};  // the thread is checkpointing (or asked to)
  std::atomic<bool> finish_{false};   // the writer should copy the rest
  std::atomic<int> frames_{0};        // the WAL's frames after the writer's last commit
  std::atomic<std::uint64_t> passes_{0};
  std::atomic<std::uint64_t> finishes_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<bool> reported_{false};
  std::atomic<bool> interrupted_{false};  // the destructor runs: no further pass
  std::thread thread_;
};

}  // namespace bblib
