// StoreFollower: keeps a server's query snapshots in step with the writes other processes commit
// to a shared library (PostgreSQL, several `bblib serve` on one database). A thread with its own
// read-only store reads the library's change counter (Store::ChangeCounter) every `interval`;
// when the counter is ahead of the count up to which the writer thread last reported its
// snapshots complete (Observe, from Store::synced_changes), it calls `catch_up(counter)`, which
// the service runs through its write queue: the writer thread compares the count with its
// store's exact synced_changes() and, when it is still behind, rebuilds every snapshot (after
// reading the counter, which becomes synced) before answering.
//
// Bound: a write committed through another server is visible to this server's queries at most
// `interval` + the write queue's wait (the batch in progress) + one rebuild of the snapshots
// after it committed (docs/deploy.md gives measured figures).
//
// Ownership: owns its store and thread; `catch_up` must stay callable until Stop() returns.
// Thread-safety: Observe from any thread; Start and Stop (also run by the destructor) from the
// owner's; Stop joins the thread.
// Failures: a counter that cannot be read (database down) or a failed catch-up is reported on
// stderr once per failure streak and retried at the next poll; serving goes on meanwhile.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/status.h"
#include "storage/store.h"

namespace bblib {

class StoreFollower {
 public:
  using CatchUp = std::function<Status(std::int64_t changes)>;

  // Opens a read-only store on `location`. `synced`: the count the snapshots are complete up
  // to now.
  static Result<std::unique_ptr<StoreFollower>> Open(const std::string& location,
                                                     std::chrono::milliseconds interval,
                                                     std::int64_t synced);
  // Starts polling (once), calling `catch_up` on the follower's thread.
  void Start(CatchUp catch_up);
  ~StoreFollower();
  StoreFollower(const StoreFollower&) = delete;
  StoreFollower& operator=(const StoreFollower&) = delete;

  // The writer thread's snapshots are complete up to `synced` (after each batch).
  void Observe(std::int64_t synced) { synced_.store(synced); }

  // Stops polling and joins the thread (waits for a catch-up in progress). Idempotent.
  void Stop();

  // Catch-ups requested so far (each made the writer look; it rebuilt when still behind).
  std::uint64_t catch_ups() const { return catch_ups_.load(); }

 private:
  StoreFollower(std::unique_ptr<Store> store, std::chrono::milliseconds interval,
                std::int64_t synced);
  void Run();

  std::unique_ptr<Store> store_;
  const std::chrono::milliseconds interval_;
  CatchUp catch_up_;  // set by Start, before the thread runs
  std::atomic<std::int64_t> synced_;
  std::atomic<std::uint64_t> catch_ups_{0};

  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace bblib
