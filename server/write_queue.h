// WriteQueue: the server's one writer. A thread owns the write Store; request threads Submit()
// write operations and block until the batch holding theirs is committed (group commit: every
// operation queued while the previous batch committed goes into the next transaction, up to
// `max_batch` operations or `max_wait` of gathering, or until the writers answered last are
// back: WriteQueueOptions::adaptive_wait_cap). Each operation runs in its own savepoint,
// so one failing request does not fail the others. After a commit and before any submitter is
// answered, `on_commit` runs on the writer thread (the server updates its query snapshot there),
// so an acknowledged write is visible to the next query. A batch's submitters are answered
// together: the writer stores every operation's Status in the batch's completion and wakes all of
// them with one notify_all (one futex wake for the batch, not one per operation). When idle, the
// queue calls `on_idle` once per idle period (WAL checkpoints).
//
// Thread-safe: Submit may be called from any thread. Stop() drains what is queued, commits it,
// and joins the thread; Submit after Stop fails with kUnavailable.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/status.h"
#include "storage/store.h"

namespace bblib {

struct WriteQueueOptions {
  std::size_t max_batch = 256;                       // operations per transaction
  // Extra gathering time for a batch. 0 (the default) takes what queued while the previous
  // batch committed, which already groups concurrent writers without adding latency.
  std::chrono::microseconds max_wait{0};
  std::chrono::milliseconds idle_after{500};         // quiet time before on_idle runs
  // Waiting for the answered writers to come back: after a batch of b operations, with q more
  // queued when it was answered, the next batch waits until b + q operations are queued, at
  // most as long as the last commit took and at most `adaptive_wait_cap`. Writers that each
  // wait for their commit (HTTP clients) otherwise split into two groups that alternate,
  // each paying a whole commit (fsync) per half of them; one batch of all pays it once, which
  // is better whenever the fsync takes longer than a writer's round trip. A lone writer is not
  // delayed (its batch is complete when it arrives); one that does not come back costs the
  // others at most the cap once. 0 disables it.
  std::chrono::microseconds adaptive_wait_cap{2000};
};

class WriteQueue {
 public:
  using Operation = std::function<Status(Store&)>;
  // Runs on the writer thread after each batch, before its submitters are answered, with the
  // write store (reads there see the commit): `committed` is false when the commit failed
  // (then every op of the batch fails and nothing is durable).
  using CommitHook = std::function<void(Store& store, bool committed, std::size_t batch_size)>;
  using IdleHook = std::function<void(Store&)>;

  WriteQueue(std::unique_ptr<Store> store, WriteQueueOptions options, CommitHook on_commit,
             IdleHook on_idle);
  ~WriteQueue();
  WriteQueue(const WriteQueue&) = delete;
  WriteQueue& operator=(const WriteQueue&) = delete;

  // Queues `op` and waits until its batch is committed; returns the op's Status, or the
  // commit's failure. The op runs on the writer thread and may fill outputs it captured.
  Status Submit(Operation op);

  // Stops accepting, commits everything queued, joins the writer thread. Idempotent.
  void Stop();

  // Batches committed and operations written since start (for /metrics).
  std::uint64_t batches() const;
  std::uint64_t operations() const;
  // Operations queued and not yet taken into a batch.
  std::size_t queued() const;

 private:
  // The outcome of one batch: a Status per operation, published by `done`. The writer sets it
  // under `mutex` and wakes every submitter with one notify_all; it never waits for them.
  struct Completion {
    std::mutex mutex;
    std::condition_variable cv;
    bool done = false;               // guarded by mutex
    std::vector<Status> results;     // written before done, read after it
  };
  // Queued operations that will form one batch (at most max_batch; only the last segment of
  // the queue takes new operations), with the completion their submitters wait on.
  struct Segment {
    std::vector<Operation> ops;
    std::shared_ptr<Completion> completion;
  };

  void Run();

  std::unique_ptr<Store> store_;
  const WriteQueueOptions options_;
  const CommitHook on_commit_;
  const IdleHook on_idle_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Segment> queue_;
  std::size_t queued_ = 0;  // operations in queue_
  bool stopping_ = false;
  std::uint64_t batches_ = 0;
  std::uint64_t operations_ = 0;
  std::thread thread_;
};

}  // namespace bblib
