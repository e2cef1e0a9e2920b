// WriteQueue on a real SQLite library file: the operations of one batch are answered together
// (one completion per batch) yet each with its own Status; a failing operation is rolled back
// alone; max_batch splits a long queue into batches, each answered after its own commit; Stop
// drains what is queued; what was acknowledged is there after close and reopen. GatherPolicy
// waits for the writers answered last at most a commit's measured fixed cost.
#include "server/write_queue.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/write_queue_fixture.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::MustOpen;
using testing::Populate;
using testing::RandomExperiences;
using testing::TempDir;

// A writer whose first operation blocks until Release(), so the test can queue operations
// behind it and know exactly which ones form the next batches.
class WriteQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.File("library.db");
    auto store = MustOpen(path_);
    ASSERT_NE(store, nullptr);
    Populate(*store);
  }

  void StartQueue(WriteQueueOptions options) {
    OpenOptions open;
    open.hold_writer_lock = true;
    queue_ = std::make_unique<WriteQueue>(
        MustOpen(path_, open), options,
        [this](Store&, bool committed, std::size_t size, std::chrono::nanoseconds) {
          std::lock_guard<std::mutex> lock(mutex_);
          batch_sizes_.push_back(committed ? static_cast<int>(size) : -1);
          commits_.fetch_add(1);
        },
        nullptr);
  }

  // Submits an operation that blocks the writer thread until Release(); returns once it runs.
  void Block() {
    blocker_ = std::async(std::launch::async, [this] {
      return queue_->Submit([this](Store&) {
        running_.set_value();
        gate_.get_future().wait();
        return Status::Ok();
      });
    });
    running_.get_future().wait();
  }
  void Release() { gate_.set_value(); }

  // Waits (at most 10 s) until `n` operations are queued behind the blocker.
  void WaitQueued(std::size_t n) {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (queue_->queued() < n && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_EQ(queue_->queued(), n);
  }

  static WriteQueue::Operation Record(Experience e) { return testing::RecordOne(std::move(e)); }

  // Records `e` on a new thread: `status` is its answer, `commits_seen` the commits made by
  // then (an operation is answered only after its batch's commit hook ran).
  std::thread SubmitInThread(const Experience& e, Status& status, int& commits_seen) {
    return std::thread([this, &e, &status, &commits_seen] {
      status = queue_->Submit(Record(e));
      commits_seen = commits_.load();
    });
  }

  std::int64_t StoredExperiences() {
    queue_.reset();  // closes the write connection
    return testing::StoredExperiences(path_);
  }

  TempDir dir_;
  std::string path_;
  std::unique_ptr<WriteQueue> queue_;
  std::promise<void> running_, gate_;
  std::future<Status> blocker_;
  std::mutex mutex_;
  std::vector<int> batch_sizes_;
  std::atomic<int> commits_{0};
};

TEST_F(WriteQueueTest, OneBatchAnswersEveryOperationWithItsOwnStatus) {
  StartQueue(WriteQueueOptions{});
  Block();
  constexpr int kOps = 12;
  std::vector<Experience> experiences = RandomExperiences(7, kOps, "e", "test");
  for (int i = 1; i < kOps; i += 2) experiences[static_cast<std::size_t>(i)].configuration = "nope";
  std::vector<Status> statuses(kOps);
  std::vector<int> commits_seen(kOps, 0);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < kOps; ++k) {
    threads.push_back(SubmitInThread(experiences[k], statuses[k], commits_seen[k]));
  }
  WaitQueued(kOps);
  Release();
  for (auto& t : threads) t.join();
  EXPECT_TRUE(blocker_.get().ok());
  for (int i = 0; i < kOps; ++i) {
    auto k = static_cast<std::size_t>(i);
    if (i % 2 == 0) {
      EXPECT_TRUE(statuses[k].ok()) << i << ": " << statuses[k].ToString();
    } else {
      EXPECT_EQ(statuses[k].code(), StatusCode::kUnprocessable) << i;
      EXPECT_NE(statuses[k].message().find("nope"), std::string::npos) << statuses[k].message();
    }
    EXPECT_EQ(commits_seen[k], 2) << i;
  }
  EXPECT_EQ(batch_sizes_, (std::vector<int>{1, kOps}));
  EXPECT_EQ(queue_->batches(), 2u);
  EXPECT_EQ(queue_->operations(), static_cast<std::uint64_t>(kOps + 1));
  EXPECT_EQ(StoredExperiences(), kOps / 2);  // the failed ones were rolled back alone
}

TEST_F(WriteQueueTest, MaxBatchSplitsTheQueueAndEachBatchIsAnsweredAfterItsCommit) {
  WriteQueueOptions options;
  options.max_batch = 4;
  options.adaptive_wait_cap = std::chrono::microseconds(0);
  StartQueue(options);
  Block();
  constexpr int kOps = 10;
  std::vector<Experience> experiences = RandomExperiences(11, kOps, "m", "test");
  std::vector<Status> statuses(kOps);
  std::vector<int> commits_seen(kOps, 0);
  std::vector<std::thread> threads;
  // One at a time, so the queue order (and with it each operation's batch) is known.
  for (std::size_t k = 0; k < kOps; ++k) {
    threads.push_back(SubmitInThread(experiences[k], statuses[k], commits_seen[k]));
    WaitQueued(k + 1);
  }
  Release();
  for (auto& t : threads) t.join();
  EXPECT_TRUE(blocker_.get().ok());
  EXPECT_EQ(batch_sizes_, (std::vector<int>{1, 4, 4, 2}));
  for (int i = 0; i < kOps; ++i) {
    auto k = static_cast<std::size_t>(i);
    EXPECT_TRUE(statuses[k].ok()) << statuses[k].ToString();
    // Operation i is in batch 2 + i / 4; it is answered after that batch's commit.
    EXPECT_GE(commits_seen[k], 2 + i / 4) << i;
  }
  EXPECT_EQ(StoredExperiences(), kOps);
}

TEST_F(WriteQueueTest, StopDrainsTheQueueAndRefusesLaterWrites) {
  StartQueue(WriteQueueOptions{});
  Block();
  constexpr int kOps = 8;
  std::vector<Experience> experiences = RandomExperiences(13, kOps, "s", "test");
  std::vector<Status> statuses(kOps);
  std::vector<int> commits_seen(kOps, 0);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < kOps; ++k) {
    threads.push_back(SubmitInThread(experiences[k], statuses[k], commits_seen[k]));
  }
  WaitQueued(kOps);
  std::thread stopper([&] { queue_->Stop(); });
  // Stop marks the queue stopping before it joins; give it the time to do so.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  Release();
  stopper.join();
  for (auto& t : threads) t.join();
  EXPECT_TRUE(blocker_.get().ok());
  for (const Status& status : statuses) EXPECT_TRUE(status.ok()) << status.ToString();
  Status late = queue_->Submit([](Store&) { return Status::Ok(); });
  EXPECT_EQ(late.code(), StatusCode::kUnavailable);
  EXPECT_EQ(StoredExperiences(), kOps);
}

// GatherPolicy (write_queue.h) with measured batches: how long the writer waits for the writers
// it answered last.
using std::chrono::microseconds;
using std::chrono::milliseconds;

// The writer thread is named, for top -H, perf and gdb; once it ends the name is gone.
TEST_F(WriteQueueTest, TheWriterThreadIsNamed) {
  auto writers = [] {
    auto names = testing::ThreadNames();
    return std::count(names.begin(), names.end(), "bblib-writer");
  };
  const auto before = writers();
  StartQueue(WriteQueueOptions{});
  // The thread names itself as it starts: the first batch has run after it did.
  ASSERT_TRUE(queue_->Submit([](Store&) { return Status::Ok(); }).ok());
  EXPECT_EQ(writers(), before + 1);
  queue_->Stop();
  EXPECT_EQ(writers(), before);
}

TEST(GatherPolicyTest, WaitsForTheAnsweredWritersAtMostTheCommitsFixedCost) {
  GatherPolicy policy(microseconds(5000));
  // 32 operations: 5 ms in WriteBatch, 1 ms of it the operations: F = 4 ms (a slow fsync).
  policy.Committed(32, milliseconds(5), milliseconds(1), 0);
  EXPECT_EQ(policy.expected(), 32u);
  EXPECT_EQ(policy.fixed_cost(), milliseconds(4));
  EXPECT_EQ(policy.Wait(10), milliseconds(4));
  EXPECT_EQ(policy.Wait(32), GatherPolicy::Duration{0});  // everyone is back: commit now
  // Two more were queued when the batch was answered: 34 are expected.
  policy.Committed(32, milliseconds(5), milliseconds(1), 2);
  EXPECT_EQ(policy.expected(), 34u);
  EXPECT_EQ(policy.Wait(33), milliseconds(4));
}

TEST(GatherPolicyTest, AFastCommitWaitsLittleAndTheCapBoundsASlowOne) {
  GatherPolicy fast(microseconds(5000));
  // F = 0.2 ms (a fast fsync): the writers that are not back within it go to the next batch.
  fast.Committed(32, microseconds(2200), microseconds(2000), 0);
  EXPECT_EQ(fast.Wait(16), microseconds(200));
  GatherPolicy slow(microseconds(5000));
  slow.Committed(32, milliseconds(40), milliseconds(2), 0);  // a 38 ms commit
  EXPECT_EQ(slow.Wait(16), microseconds(5000));
  GatherPolicy off(microseconds(0));  // the cap 0 disables waiting
  off.Committed(32, milliseconds(5), milliseconds(1), 0);
  EXPECT_EQ(off.Wait(1), GatherPolicy::Duration{0});
}

TEST(GatherPolicyTest, ALoneWriterIsNeverDelayedAndAQuietPeriodForgetsTheWriters) {
  GatherPolicy policy(microseconds(5000));
  EXPECT_EQ(policy.Wait(1), GatherPolicy::Duration{0});  // nothing measured, nobody expected
  policy.Committed(1, milliseconds(5), milliseconds(1), 0);
  EXPECT_EQ(policy.Wait(1), GatherPolicy::Duration{0});  // its batch is complete when it is back
  policy.Committed(8, milliseconds(5), milliseconds(1), 0);
  EXPECT_GT(policy.Wait(1), GatherPolicy::Duration{0});
  policy.Idle();
  EXPECT_EQ(policy.expected(), 0u);
  EXPECT_EQ(policy.Wait(1), GatherPolicy::Duration{0});
}

TEST(GatherPolicyTest, TheFixedCostFollowsTheDiskWithinAFewBatches) {
  GatherPolicy policy(microseconds(5000));
  for (int i = 0; i < 20; ++i) policy.Committed(32, milliseconds(6), milliseconds(2), 0);
  EXPECT_EQ(policy.fixed_cost(), milliseconds(4));
  // The fsync drops from 4 ms to 0.2 ms: after 12 batches the estimate is within 0.2 ms of it
  // (each batch keeps 3/4 of the difference: 3.8 ms x 0.75^12 = 0.12 ms).
  for (int i = 0; i < 12; ++i) policy.Committed(32, microseconds(2200), milliseconds(2), 0);
  EXPECT_LT(policy.fixed_cost(), microseconds(400));
  EXPECT_GT(policy.fixed_cost(), microseconds(200));
  // A batch whose operations took longer than the measured batch (clock granularity) counts 0.
  GatherPolicy odd(microseconds(5000));
  odd.Committed(4, microseconds(100), microseconds(150), 0);
  EXPECT_EQ(odd.fixed_cost(), GatherPolicy::Duration{0});
}

TEST_F(WriteQueueTest, TheWriterMeasuresTheFixedCostOfItsCommits) {
  StartQueue(WriteQueueOptions{});
  std::vector<Experience> experiences = RandomExperiences(17, 6, "f", "test");
  for (const auto& e : experiences) ASSERT_TRUE(queue_->Submit(Record(e)).ok());
  // Every commit of a library file costs something beyond its operation (BEGIN, COMMIT, fsync).
  EXPECT_GT(queue_->fixed_cost().count(), 0);
  EXPECT_LT(queue_->fixed_cost(), std::chrono::seconds(5));
  auto running = queue_->writer_cpu();
  EXPECT_GT(running.count(), 0);
  queue_->Stop();  // after the thread ended: its total
  EXPECT_GE(queue_->writer_cpu(), running);
  EXPECT_EQ(StoredExperiences(), 6);
}

// Writers that come back one after another after each answer, as HTTP clients do, while the
// writer gathers a batch (here with max_wait: a target of kWriters operations). The writer runs
// each operation as it arrives, inside the open transaction (Store::WriteBatchFrom), instead of
// idling until the batch is complete; it is woken at most once per operation. Every operation
// is still answered only after the commit of its batch, and all are stored.
TEST_F(WriteQueueTest, TheWriterRunsOperationsWhileItGathersTheirBatch) {
  using Clock = std::chrono::steady_clock;
  constexpr int kWriters = 8;
  constexpr int kRounds = 12;
  constexpr int kOps = kWriters * kRounds;
  WriteQueueOptions options;
  options.max_batch = kWriters;
  options.max_wait = std::chrono::milliseconds(500);
  StartQueue(options);
  std::vector<Experience> experiences = RandomExperiences(19, kOps, "w", "test");
  std::vector<Clock::time_point> submitted(kOps), ran(kOps);
  std::vector<int> batch_of(kOps, -1);
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      for (int r = 0; r < kRounds; ++r) {
        // Back after the answer at staggered times: 0, 1, ... 7 ms.
        std::this_thread::sleep_for(std::chrono::milliseconds(w));
        auto k = static_cast<std::size_t>(w * kRounds + r);
        WriteQueue::Operation record = Record(experiences[k]);
        submitted[k] = Clock::now();
        Status status = queue_->Submit([&, k, record](Store& store) {
          ran[k] = Clock::now();
          batch_of[k] = commits_.load();  // the batches committed before this one
          return record(store);
        });
        // Answered only after the commit of its own batch.
        if (!status.ok() || commits_.load() <= batch_of[k]) failures.fetch_add(1);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  const std::uint64_t batches = queue_->batches();
  EXPECT_EQ(queue_->operations(), static_cast<std::uint64_t>(kOps));
  EXPECT_LE(batches, static_cast<std::uint64_t>(2 * kRounds));  // they were gathered
  EXPECT_LE(queue_->writer_wakeups(), static_cast<std::uint64_t>(kOps) + batches);
  // A batch overlapped its gathering when its first operation ran before its last one was
  // submitted (a writer that waits for the whole batch first never does).
  std::map<int, std::pair<Clock::time_point, Clock::time_point>> spans;  // first run, last submit
  for (std::size_t k = 0; k < kOps; ++k) {
    auto [it, fresh] = spans.try_emplace(batch_of[k], ran[k], submitted[k]);
    if (fresh) continue;
    it->second.first = std::min(it->second.first, ran[k]);
    it->second.second = std::max(it->second.second, submitted[k]);
  }
  std::size_t overlapped = 0;
  for (const auto& [batch, span] : spans) overlapped += span.first < span.second ? 1 : 0;
  EXPECT_GE(2 * overlapped, spans.size()) << overlapped << " of " << spans.size();
  EXPECT_EQ(StoredExperiences(), kOps);
}

}  // namespace
}  // namespace bblib
