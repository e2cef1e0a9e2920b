// WriteQueue: the server's one writer. A thread owns the write Store; request threads Submit()
// write operations and block until the batch holding theirs is committed (group commit: every
// operation queued while the previous batch committed goes into the next transaction, up to
// `max_batch` operations or `max_wait` of gathering, or until the writers answered last are
// back, within what a commit's fixed cost makes worth waiting for: GatherPolicy). The batch's
// operations are streamed into the open transaction (Store::WriteBatchFrom): each runs as soon
// as it is queued, so the writer works while it gathers instead of idling until the batch is
// complete, and Submit wakes a waiting writer only when what it waits for is there. Each
// operation runs in its own savepoint, so one failing request does not fail the others. After a commit
// and before any submitter is answered, `on_commit` runs on the writer thread (the server
// updates its query snapshot there), so an acknowledged write is visible to the next query. A
// batch's submitters are answered together: the writer stores every operation's Status in the
// batch's completion and wakes all of them with one notify_all (one futex wake for the batch,
// not one per operation); `on_answered` then runs (work that need not delay the answers). When
// idle, the queue calls `on_idle` once per idle period (WAL checkpoints).
//
// SubmitAsync queues an operation without waiting: its `done` runs with the operation's Status
// on the queue's answer thread ("bblib-answer"), after the batch's commit and `on_commit`, in
// the order of the batch. The HTTP server answers ingest requests from there (the request
// thread goes back to its connection instead of sleeping until the commit: one sleep and one
// wakeup per request fewer, docs/server.md "Answers from the answer thread").
//
// Thread-safe: Submit and SubmitAsync may be called from any thread. Stop() drains what is
// queued, commits it, runs every `done`, and joins both threads; Submit and SubmitAsync after
// Stop fail with kUnavailable.
#pragma once

#include <time.h>

#include <atomic>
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
  // The longest GatherPolicy waits for writers to come back (0 disables waiting).
  std::chrono::microseconds adaptive_wait_cap{5000};
};

// How long the writer waits for the writers it answered last before it commits what is queued.
//
// After a batch of b operations waited for by their submitters (Submit; SubmitAsync's writers
// are answered later, one by one, and are not counted), with q more queued when it was
// answered, b + q operations are expected next. The writer waits until they are queued, but at most the commit's fixed cost F:
// what a batch costs beyond its operations (BEGIN, COMMIT with its fsync, the wake-ups), an
// exponential average (weight 1/4) of each batch's WriteBatch time minus its operations' time,
// and at most `cap`. Why F: with N writers that each wait for their commit and come back R after
// their answer, one batch of all costs a cycle of F + N w + R (w: one operation's writer time),
// while two alternating halves keep the writer busy, a cycle of 2 F + N w; so waiting for
// everyone pays exactly when F > R. Waiting up to F gathers the writers that come back within F
// and leaves the later ones to the next batch, which overlaps with their round trip. With this
// machine's fsync at 4 ms that makes one batch of all 32 HTTP clients; at 0.2 ms, two overlapping
// groups (docs/performance.md "Session 5: ingest pipeline"). A lone writer is never delayed
// (its batch is complete when it arrives); one that does not come back costs the others at
// most min(F, cap) once.
//
// Thread-compatible: the writer thread owns it.
class GatherPolicy {
 public:
  using Duration = std::chrono::steady_clock::duration;
  explicit GatherPolicy(std::chrono::microseconds cap) : cap_(cap) {}

  // A batch was committed (or failed) in `batch_time`, of which its operations took
  // `ops_time`; `returning` of its writers are expected back soon (Submit's, woken now), and
  // `queued` more were waiting when it was answered.
  void Committed(std::size_t returning, Duration batch_time, Duration ops_time,
                 std::size_t queued);
  // A quiet period: nobody is known to be coming back.
  void Idle() { expected_ = 0; }

  std::size_t expected() const { return expected_; }  // operations to wait for
  Duration fixed_cost() const { return fixed_; }       // the estimate of F
  // How long to wait for `expected()` operations when `queued` are waiting (0: commit now).
  Duration Wait(std::size_t queued) const;

 private:
  std::chrono::microseconds cap_;
  std::size_t expected_ = 0;
  Duration fixed_{0};
  bool measured_ = false;
};

class WriteQueue {
 public:
  using Operation = std::function<Status(Store&)>;
  // Runs on the answer thread with the operation's Status (or the commit's failure).
  using Done = std::function<void(Status)>;
  // Runs on the writer thread after each batch, before its submitters are answered, with the
  // write store (reads there see the commit): `committed` is false when the commit failed
  // (then every op of the batch fails and nothing is durable). `commit_time` is the batch's
  // wall time in the writer beyond its operations' own and beyond waiting for operations:
  // BEGIN, the savepoints, COMMIT with its fsync, and a checkpoint SQLite runs inside the
  // commit (what GatherPolicy calls the fixed cost; the server's /metrics histogram of it).
  using CommitHook = std::function<void(Store& store, bool committed, std::size_t batch_size,
                                        std::chrono::nanoseconds commit_time)>;
  using IdleHook = std::function<void(Store&)>;
  // Runs on the writer thread after each batch's submitters were woken, when the writer would
  // otherwise wait (at the latest after the next batch's answers, and before Stop returns):
  // work that must delay neither the answers nor the next batch (the server frees the
  // snapshots the batch replaced there).
  using AnsweredHook = std::function<void()>;

  WriteQueue(std::unique_ptr<Store> store, WriteQueueOptions options, CommitHook on_commit,
             IdleHook on_idle, AnsweredHook on_answered = nullptr);
  ~WriteQueue();
  WriteQueue(const WriteQueue&) = delete;
  WriteQueue& operator=(const WriteQueue&) = delete;

  // Queues `op` and waits until its batch is committed; returns the op's Status, or the
  // commit's failure. The op runs on the writer thread and may fill outputs it captured.
  Status Submit(Operation op);
  // Queues `op` and returns at once: Ok when it is queued (`done` will run, exactly once), else
  // the refusal (kUnavailable while stopping; `done` never runs).
  Status SubmitAsync(Operation op, Done done);

  // Stops accepting, commits everything queued, joins the writer thread. Idempotent.
  void Stop();

  // Batches committed and operations written since start (for /metrics).
  std::uint64_t batches() const;
  std::uint64_t operations() const;
  // Operations queued and not yet taken into a batch.
  std::size_t queued() const;
  // CPU time of the writer thread so far (its total once it has ended; 0 where the clock is
  // not available).
  std::chrono::nanoseconds writer_cpu() const;
  // GatherPolicy's current estimate of a commit's fixed cost (for tests and benchmarks).
  std::chrono::nanoseconds fixed_cost() const;
  // How often the writer thread woke from waiting for operations (for tests: Submit wakes it
  // only when what it waits for is there, not once per operation).
  std::uint64_t writer_wakeups() const;

 private:
  // The outcome of one batch: a Status per operation, published by `done`. The writer stores
  // the results, sets `done` (release) and wakes every submitter with one futex wake; it never
  // waits for them. The submitters wait on `done` itself (a futex, no mutex), so the ones woken
  // together do not queue behind each other on a lock (a condition variable's notify_all
  // wakes them all into the same mutex).
  struct Completion {
    std::atomic<std::uint32_t> done{0};  // 0 until `results` is complete
    std::vector<Status> results;         // written before done, read after it
    void Publish();                      // the writer: done = 1, wake every waiter
    void Wait() const;                   // a submitter: until done
  };
  // Queued operations that will form one batch (at most max_batch; only the last segment of
  // the queue takes new operations), with the completion their submitters wait on.
  struct Segment {
    std::vector<Operation> ops;
    std::vector<Done> dones;  // per op: SubmitAsync's, empty for Submit's
    std::size_t waiters = 0;  // Submit's ops (they wait on the completion)
    std::shared_ptr<Completion> completion;
    bool closed = false;  // its batch is complete: Submit starts a new segment
  };
  // A committed batch's SubmitAsync callbacks, for the answer thread.
  struct Answers {
    std::vector<Done> dones;  // empty entries: Submit's ops
    std::shared_ptr<Completion> completion;
  };

  Status Queue(Operation op, Done done, std::shared_ptr<Completion>* completion,
               std::size_t* index);
  void Run();
  void RunAnswers();  // the answer thread

  std::unique_ptr<Store> store_;
  const WriteQueueOptions options_;
  const CommitHook on_commit_;
  const IdleHook on_idle_;
  const AnsweredHook on_answered_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Segment> queue_;
  std::size_t queued_ = 0;  // operations in queue_
  // Submit wakes the writer only once queued_ reaches this (set by the writer before it
  // waits: 1 while idle, its gathering target while gathering, kNoWake while it writes).
  std::size_t wake_at_ = 1;
  std::uint64_t wakeups_ = 0;
  bool stopping_ = false;
  std::uint64_t batches_ = 0;
  std::uint64_t operations_ = 0;
  std::chrono::nanoseconds fixed_cost_{0};  // a copy of GatherPolicy's, under mutex_
  // The writer thread's CPU clock, and its final reading (written by the thread as it ends).
  clockid_t cpu_clock_{};
  bool has_cpu_clock_ = false;
  std::atomic<bool> ended_{false};
  std::atomic<std::int64_t> final_cpu_ns_{0};
  std::thread thread_;
  // The answer thread's queue (SubmitAsync's callbacks of committed batches).
  std::mutex answers_mutex_;
  std::condition_variable answers_wake_;
  std::deque<Answers> answers_;
  bool answers_stopping_ = false;
  std::thread answer_thread_;
};

}  // namespace bblib
