#include "server/write_queue.h"

#include <algorithm>
#include <utility>

namespace bblib {

WriteQueue::WriteQueue(std::unique_ptr<Store> store, WriteQueueOptions options,
                       CommitHook on_commit, IdleHook on_idle)
    : store_(std::move(store)),
      options_(options),
      on_commit_(std::move(on_commit)),
      on_idle_(std::move(on_idle)) {
  thread_ = std::thread([this] { Run(); });
}

WriteQueue::~WriteQueue() { Stop(); }

Status WriteQueue::Submit(Operation op) {
  auto job = std::make_unique<Job>();
  job->op = std::move(op);
  std::future<Status> done = job->done.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return Status(StatusCode::kUnavailable, "the server is shutting down");
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
  return done.get();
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

void WriteQueue::Run() {
  using Clock = std::chrono::steady_clock;
  bool idle_done = true;  // nothing written yet: nothing to checkpoint
  std::size_t expected = 0;        // operations expected in the next batch (adaptive wait)
  Clock::duration last_commit{0};  // how long the last batch's WriteBatch took
  while (true) {
    std::vector<std::unique_ptr<Job>> batch;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (idle_done) {
        wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      } else if (!wake_.wait_for(lock, options_.idle_after,
                                 [&] { return stopping_ || !queue_.empty(); })) {
        lock.unlock();
        if (on_idle_) on_idle_(*store_);
        idle_done = true;
        expected = 0;  // after a quiet period nobody is known to be coming back
        continue;
      }
      if (queue_.empty() && stopping_) break;
      // Gather what is queued now, and with a max_wait what arrives within it (up to max_batch).
      if (options_.max_wait.count() > 0 && queue_.size() < options_.max_batch) {
        auto deadline = Clock::now() + options_.max_wait;
        wake_.wait_until(lock, deadline,
                         [&] { return stopping_ || queue_.size() >= options_.max_batch; });
      } else if (options_.adaptive_wait_cap.count() > 0) {
        const std::size_t target = std::min(expected, options_.max_batch);
        if (queue_.size() < target) {
          auto deadline =
              Clock::now() + std::min<Clock::duration>(last_commit, options_.adaptive_wait_cap);
          wake_.wait_until(lock, deadline,
                           [&] { return stopping_ || queue_.size() >= target; });
        }
      }
      while (!queue_.empty() && batch.size() < options_.max_batch) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    std::vector<Operation> ops;
    ops.reserve(batch.size());
    for (auto& job : batch) ops.push_back(job->op);
    auto commit_start = Clock::now();
    Result<std::vector<Status>> results = store_->WriteBatch(ops);
    last_commit = Clock::now() - commit_start;
    if (on_commit_) on_commit_(*store_, results.ok(), batch.size());
    if (results.ok()) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++batches_;
      operations_ += batch.size();
    }
    {
      // The writers answered now are expected back, with those already queued.
      std::lock_guard<std::mutex> lock(mutex_);
      expected = batch.size() + queue_.size();
    }
    for (std::size_t i = 0; i < batch.size(); ++i) {
      batch[i]->done.set_value(results.ok() ? (*results)[i] : results.status());
    }
    idle_done = false;
  }
  if (!idle_done && on_idle_) on_idle_(*store_);
}

}  // namespace bblib
