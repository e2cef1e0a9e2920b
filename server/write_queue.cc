#include "server/write_queue.h"

#include <pthread.h>
#include <time.h>

#include <algorithm>
#include <utility>

namespace bblib {

void GatherPolicy::Committed(std::size_t size, Duration batch_time, Duration ops_time,
                             std::size_t queued) {
  expected_ = size + queued;  // the writers answered now are expected back, with the queued ones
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
                       CommitHook on_commit, IdleHook on_idle)
    : store_(std::move(store)),
      options_(options),
      on_commit_(std::move(on_commit)),
      on_idle_(std::move(on_idle)) {
  thread_ = std::thread([this] { Run(); });
  has_cpu_clock_ = pthread_getcpuclockid(thread_.native_handle(), &cpu_clock_) == 0;
}

WriteQueue::~WriteQueue() { Stop(); }

Status WriteQueue::Submit(Operation op) {
  const std::size_t cap = std::max<std::size_t>(1, options_.max_batch);
  std::shared_ptr<Completion> completion;
  std::size_t index = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return Status(StatusCode::kUnavailable, "the server is shutting down");
    if (queue_.empty() || queue_.back().ops.size() >= cap) {
      queue_.push_back(Segment{{}, std::make_shared<Completion>()});
    }
    Segment& segment = queue_.back();
    index = segment.ops.size();
    segment.ops.push_back(std::move(op));
    completion = segment.completion;
    ++queued_;
  }
  wake_.notify_one();
  std::unique_lock<std::mutex> lock(completion->mutex);
  completion->cv.wait(lock, [&] { return completion->done; });
  return completion->results[index];
}

void WriteQueue::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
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

void WriteQueue::Run() {
  using Clock = std::chrono::steady_clock;
  const std::size_t cap = std::max<std::size_t>(1, options_.max_batch);
  bool idle_done = true;  // nothing written yet: nothing to checkpoint
  GatherPolicy policy(options_.adaptive_wait_cap);
  // The operations' own time in the batch being written (the rest of it is the fixed cost).
  Clock::duration ops_time{0};
  std::vector<Operation> timed;
  while (true) {
    Segment batch;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (idle_done) {
        wake_.wait(lock, [&] { return stopping_ || queued_ > 0; });
      } else if (!wake_.wait_for(lock, options_.idle_after,
                                 [&] { return stopping_ || queued_ > 0; })) {
        lock.unlock();
        if (on_idle_) on_idle_(*store_);
        idle_done = true;
        policy.Idle();  // after a quiet period nobody is known to be coming back
        continue;
      }
      if (queued_ == 0 && stopping_) break;
      // Gather what is queued now, and with a max_wait what arrives within it (up to max_batch).
      if (options_.max_wait.count() > 0 && queued_ < cap) {
        auto deadline = Clock::now() + options_.max_wait;
        wake_.wait_until(lock, deadline, [&] { return stopping_ || queued_ >= cap; });
      } else {
        Clock::duration wait = policy.Wait(queued_);
        if (wait.count() > 0) {
          const std::size_t target = std::min(policy.expected(), cap);
          wake_.wait_until(lock, Clock::now() + wait,
                           [&] { return stopping_ || queued_ >= target; });
        }
      }
      // The first segment is the batch: every segment but the last holds max_batch operations.
      batch = std::move(queue_.front());
      queue_.pop_front();
      queued_ -= batch.ops.size();
    }
    const std::size_t size = batch.ops.size();
    // Each operation timed, so that the policy sees what the batch cost beyond them.
    ops_time = Clock::duration{0};
    timed.clear();
    timed.reserve(size);
    for (Operation& op : batch.ops) {
      timed.emplace_back([&ops_time, &op](Store& store) {
        auto start = Clock::now();
        Status status = op(store);
        ops_time += Clock::now() - start;
        return status;
      });
    }
    auto commit_start = Clock::now();
    Result<std::vector<Status>> results = store_->WriteBatch(timed);
    Clock::duration batch_time = Clock::now() - commit_start;
    bool committed = results.ok();
    if (on_commit_) on_commit_(*store_, committed, size);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (committed) {
        ++batches_;
        operations_ += size;
      }
      policy.Committed(size, batch_time, ops_time, queued_);
      fixed_cost_ = std::chrono::duration_cast<std::chrono::nanoseconds>(policy.fixed_cost());
    }
    Completion& completion = *batch.completion;
    if (committed && results->size() == size) {
      completion.results = std::move(*results);
    } else {
      Status failure = committed ? Internal("the write batch returned the wrong number of results")
                                 : results.status();
      completion.results.assign(size, failure);
    }
    {
      std::lock_guard<std::mutex> lock(completion.mutex);
      completion.done = true;
    }
    completion.cv.notify_all();  // one wake-up for the whole batch
    idle_done = false;
  }
  if (!idle_done && on_idle_) on_idle_(*store_);
  final_cpu_ns_.store(ThreadCpuNs(CLOCK_THREAD_CPUTIME_ID));
  ended_.store(true, std::memory_order_release);
}

}  // namespace bblib
