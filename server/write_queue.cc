#include "server/write_queue.h"

#include <linux/futex.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <exception>
#include <deque>
#include <limits>
#include <utility>

namespace bblib {

namespace {

constexpr std::size_t kNoWake = std::numeric_limits<std::size_t>::max();

// The futex word of an atomic (the kernel reads the 32-bit value in place).
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
              std::atomic<std::uint32_t>::is_always_lock_free);
std::uint32_t* FutexWord(const std::atomic<std::uint32_t>* a) {
  return reinterpret_cast<std::uint32_t*>(const_cast<std::atomic<std::uint32_t>*>(a));
}

}  // namespace

void WriteQueue::Completion::Publish() {
  done.store(1, std::memory_order_release);
  // futex(2): wake every thread waiting on the word (INT_MAX of them).
  (void)syscall(SYS_futex, FutexWord(&done), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}

void WriteQueue::Completion::Wait() const {
  // FUTEX_WAIT sleeps only while the word is still 0 (else EAGAIN at once); EINTR and spurious
  // returns loop back to the check.
  while (done.load(std::memory_order_acquire) == 0) {
    (void)syscall(SYS_futex, FutexWord(&done), FUTEX_WAIT_PRIVATE, 0, nullptr, nullptr, 0);
  }
}

void GatherPolicy::Committed(std::size_t returning, Duration batch_time, Duration ops_time,
                             std::size_t queued) {
  expected_ = returning + queued;  // the writers woken now are expected back, and the queued
  Duration sample = std::max<Duration>(Duration{0}, batch_time - ops_time);
  // An exponential average with weight 1/4: a few batches follow a change of the disk's fsync.
  fixed_ = measured_ ? fixed_ + (sample - fixed_) / 4 : sample;
  measured_ = true;
}

GatherPolicy::Duration GatherPolicy::Wait(std::size_t queued) const {
  if (cap_.count() <= 0 || queued >= expected_) return Duration{0};
  return std::min<Duration>(fixed_, cap_);
}

WriteQueue::WriteQueue(std::unique_ptr<Store> store, WriteQueueOptions options,
                       CommitHook on_commit, IdleHook on_idle, AnsweredHook on_answered)
    : store_(std::move(store)),
      options_(options),
      on_commit_(std::move(on_commit)),
      on_idle_(std::move(on_idle)),
      on_answered_(std::move(on_answered)) {
  thread_ = std::thread([this] { Run(); });
  answer_thread_ = std::thread([this] { RunAnswers(); });
  has_cpu_clock_ = pthread_getcpuclockid(thread_.native_handle(), &cpu_clock_) == 0;
}

WriteQueue::~WriteQueue() { Stop(); }

Status WriteQueue::Queue(Operation op, Done done, std::shared_ptr<Completion>* completion,
                         std::size_t* index) {
  const std::size_t cap = std::max<std::size_t>(1, options_.max_batch);
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return Status(StatusCode::kUnavailable, "the server is shutting down");
    if (queue_.empty() || queue_.back().closed || queue_.back().ops.size() >= cap) {
      queue_.push_back(Segment{{}, {}, 0, std::make_shared<Completion>(), false});
      // Room for a typical batch, so the vectors do not grow under the mutex op by op.
      queue_.back().ops.reserve(std::min<std::size_t>(cap, 64));
      queue_.back().dones.reserve(std::min<std::size_t>(cap, 64));
    }
    Segment& segment = queue_.back();
    *index = segment.ops.size();
    if (!done) ++segment.waiters;
    segment.ops.push_back(std::move(op));
    segment.dones.push_back(std::move(done));
    *completion = segment.completion;
    ++queued_;
    wake = queued_ >= wake_at_;
  }
  if (wake) wake_.notify_one();
  return Status::Ok();
}

Status WriteQueue::Submit(Operation op) {
  std::shared_ptr<Completion> completion;
  std::size_t index = 0;
  BBLIB_RETURN_IF_ERROR(Queue(std::move(op), nullptr, &completion, &index));
  completion->Wait();
  return completion->results[index];
}

Status WriteQueue::SubmitAsync(Operation op, Done done) {
  if (!done) return Internal("SubmitAsync needs a callback");
  std::shared_ptr<Completion> completion;
  std::size_t index = 0;
  return Queue(std::move(op), std::move(done), &completion, &index);
}

void WriteQueue::RunAnswers() {
  (void)pthread_setname_np(pthread_self(), "bblib-answer");
  std::unique_lock<std::mutex> lock(answers_mutex_);
  while (true) {
    answers_wake_.wait(lock, [this] { return answers_stopping_ || !answers_.empty(); });
    if (answers_.empty()) break;  // stopping, and every batch answered
    Answers batch = std::move(answers_.front());
    answers_.pop_front();
    lock.unlock();
    for (std::size_t i = 0; i < batch.dones.size(); ++i) {
      if (!batch.dones[i]) continue;
      try {
        batch.dones[i](batch.completion->results[i]);
      } catch (const std::exception& e) {  // the callback's owner cleans up (its destructors)
        std::fprintf(stderr, "bblib: an answer callback failed: %s\n", e.what());
      } catch (...) {
        std::fprintf(stderr, "bblib: an answer callback failed\n");
      }
    }
    lock.lock();
  }
}

void WriteQueue::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  {  // the writer answered its last batch: the answer thread runs what is left, then ends
    std::lock_guard<std::mutex> lock(answers_mutex_);
    answers_stopping_ = true;
  }
  answers_wake_.notify_one();
  if (answer_thread_.joinable()) answer_thread_.join();
}

std::uint64_t WriteQueue::batches() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return batches_;
}

std::uint64_t WriteQueue::operations() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return operations_;
}

std::size_t WriteQueue::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queued_;
}

namespace {

std::int64_t ThreadCpuNs(clockid_t clock) {
  timespec now{};
  if (clock_gettime(clock, &now) != 0) return 0;
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace

std::chrono::nanoseconds WriteQueue::writer_cpu() const {
  if (ended_.load(std::memory_order_acquire)) return std::chrono::nanoseconds(final_cpu_ns_.load());
  return std::chrono::nanoseconds(has_cpu_clock_ ? ThreadCpuNs(cpu_clock_) : 0);
}

std::chrono::nanoseconds WriteQueue::fixed_cost() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fixed_cost_;
}

std::uint64_t WriteQueue::writer_wakeups() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return wakeups_;
}

void WriteQueue::Run() {
  using Clock = std::chrono::steady_clock;
  // Named for `top -H`, perf and gdb (Linux allows 15 characters).
  (void)pthread_setname_np(pthread_self(), "bblib-writer");
  const std::size_t cap = std::max<std::size_t>(1, options_.max_batch);
  bool idle_done = true;  // nothing written yet: nothing to checkpoint
  GatherPolicy policy(options_.adaptive_wait_cap);
  std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
  // Waits until `target` operations are queued (or Stop), at most until `deadline`; false at
  // the deadline. Submit notifies only once queued_ reaches wake_at_; both run under mutex_,
  // so no wake-up is lost. Called with `lock` held.
  auto wait_for_ops = [&](std::size_t target, const Clock::time_point* deadline) {
    wake_at_ = target;
    bool reached = true;
    while (!stopping_ && queued_ < target) {
      if (deadline == nullptr) {
        wake_.wait(lock);
      } else if (wake_.wait_until(lock, *deadline) == std::cv_status::timeout) {
        reached = stopping_ || queued_ >= target;
        break;
      }
      ++wakeups_;
    }
    wake_at_ = kNoWake;  // working: Submit need not wake the writer
    return reached;
  };
  // on_answered_ of the last batch, not run yet: it runs when the writer would otherwise wait
  // (nothing queued, or caught up inside a batch), so operations already queued for the next
  // batch are not delayed by it either; at the latest after the next batch's answers (so at
  // most two batches' worth of it is ever pending). Called with `lock` held; unlocks around it.
  bool answered_pending = false;
  auto run_answered = [&] {
    if (!answered_pending) return;
    answered_pending = false;
    lock.unlock();
    on_answered_();
    lock.lock();
  };
  while (true) {
    lock.lock();
    if (queued_ == 0) run_answered();
    if (idle_done) {
      wait_for_ops(1, nullptr);
    } else {
      const Clock::time_point idle_deadline = Clock::now() + options_.idle_after;
      if (!wait_for_ops(1, &idle_deadline)) {
        wake_at_ = 1;  // on_idle runs unlocked: a Submit meanwhile must not be missed
        lock.unlock();
        if (on_idle_) on_idle_(*store_);
        idle_done = true;
        policy.Idle();  // after a quiet period nobody is known to be coming back
        continue;
      }
    }
    if (queued_ == 0 && stopping_) break;
    // The batch is the first segment. Its operations run as they arrive (streamed into the
    // open transaction, Store::WriteBatchFrom), so the writer works while it gathers: it takes
    // every operation already queued, and waits for more until `target` were taken (the
    // writers answered last, GatherPolicy; max_batch with a max_wait) or until `deadline`.
    const Clock::time_point start = Clock::now();
    Clock::time_point deadline = start;
    std::size_t target = 0;
    if (options_.max_wait.count() > 0 && queued_ < cap) {
      deadline = start + options_.max_wait;
      target = cap;
    } else if (Clock::duration wait = policy.Wait(queued_); wait.count() > 0) {
      deadline = start + wait;
      target = std::min(policy.expected(), cap);
    }
    Segment* segment = &queue_.front();  // deque: stays valid while Submit appends
    std::shared_ptr<Completion> completion = segment->completion;
    lock.unlock();

    std::size_t taken = 0;
    bool closed = false;
    Clock::duration ops_time{0};  // the operations' own time
    Clock::duration waited{0};    // time spent waiting for operations inside the batch
    // Each operation taken, wrapped to time it, at an address that stays valid (and a
    // function that stays the same) until WriteBatchFrom returns: an engine may run it at
    // once (SQLite) or only after the last one is taken (the default, PostgreSQL).
    std::deque<Operation> taken_ops;
    std::vector<Done> taken_dones;  // SubmitAsync's callbacks, by position in the batch
    std::size_t waiters = 0;        // Submit's ops in the batch (read when it is closed)
    // Once `target` operations are there (or at the deadline, or on Stop) the batch is what is
    // queued at that moment: the segment is closed, so later Submits start the next one.
    std::size_t limit = kNoWake;
    auto freeze = [&] {
      segment->closed = true;
      limit = segment->ops.size();
    };
    // Done with the segment (every operation of it taken): off the queue.
    auto close = [&] {
      if (limit == kNoWake) freeze();
      waiters = segment->waiters;
      queue_.pop_front();
      closed = true;
    };
    auto next = [&]() -> const std::function<Status(Store&)>* {
      std::lock_guard<std::unique_lock<std::mutex>> hold(lock);
      while (true) {
        if (limit == kNoWake &&
            (stopping_ || segment->ops.size() >= target || Clock::now() >= deadline)) {
          freeze();
        }
        if (taken < std::min({segment->ops.size(), limit, cap})) {
          taken_dones.push_back(std::move(segment->dones[taken]));
          taken_ops.emplace_back(
              [&ops_time, op = std::move(segment->ops[taken++])](Store& store) {
                auto op_start = Clock::now();
                Status status = op(store);
                ops_time += Clock::now() - op_start;
                return status;
              });
          --queued_;
          return &taken_ops.back();
        }
        if (limit != kNoWake || taken >= cap) break;
        if (answered_pending) {  // caught up: the previous batch's hook first, then look again
          auto hook_start = Clock::now();
          run_answered();
          waited += Clock::now() - hook_start;  // not the commit's fixed cost (GatherPolicy)
          continue;
        }
        auto wait_start = Clock::now();
        wait_for_ops(1, &deadline);  // the segment is open and not full: it gets the next one
        waited += Clock::now() - wait_start;
      }
      close();
      return nullptr;
    };
    Result<std::vector<Status>> results = store_->WriteBatchFrom(next);
    Clock::duration batch_time = Clock::now() - start - waited;
    if (!closed) {
      // The batch failed before it took everything: the rest fails with it.
      std::lock_guard<std::unique_lock<std::mutex>> hold(lock);
      queued_ -= segment->ops.size() - taken;
      for (; taken < segment->ops.size(); ++taken) {
        taken_dones.push_back(std::move(segment->dones[taken]));
      }
      close();
    }
    const std::size_t size = taken;
    bool committed = results.ok();
    const auto commit_time = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::max<Clock::duration>(Clock::duration{0}, batch_time - ops_time));
    if (on_commit_) on_commit_(*store_, committed, size, commit_time);
    lock.lock();
    if (committed) {
      ++batches_;
      operations_ += size;
    }
    // Only Submit's writers come back right after their wake-up: SubmitAsync's are answered
    // one by one from the answer thread and return later (measured: waiting for them made
    // batches larger and ingest over HTTP 2-10 % slower, docs/performance.md "Session 13").
    policy.Committed(waiters, batch_time, ops_time, queued_);
    fixed_cost_ = std::chrono::duration_cast<std::chrono::nanoseconds>(policy.fixed_cost());
    lock.unlock();
    if (committed && results->size() == size) {
      completion->results = std::move(*results);
    } else {
      Status failure = committed ? Internal("the write batch returned the wrong number of results")
                                 : results.status();
      completion->results.assign(size, failure);
    }
    if (waiters > 0) {
      completion->Publish();  // one wake-up for the whole batch
    } else {
      completion->done.store(1, std::memory_order_release);  // nobody waits on it
    }
    if (waiters < size) {  // SubmitAsync's callbacks: to the answer thread
      {
        std::lock_guard<std::mutex> hold(answers_mutex_);
        answers_.push_back(Answers{std::move(taken_dones), completion});
      }
      answers_wake_.notify_one();
    }
    if (answered_pending) on_answered_();  // the batch before this one's, still pending
    answered_pending = static_cast<bool>(on_answered_);
    idle_done = false;
  }
  lock.unlock();
  if (answered_pending) on_answered_();
  if (!idle_done && on_idle_) on_idle_(*store_);
  final_cpu_ns_.store(ThreadCpuNs(CLOCK_THREAD_CPUTIME_ID));
  ended_.store(true, std::memory_order_release);
}

}  // namespace bblib
