// WriteQueue on a real SQLite library file: the operations of one batch are answered together
// (one completion per batch) yet each with its own Status; a failing operation is rolled back
// alone; max_batch splits a long queue into batches, each answered after its own commit; Stop
// drains what is queued; what was acknowledged is there after close and reopen.
#include "server/write_queue.h"

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/storage/store_fixtures.h"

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
        [this](Store&, bool committed, std::size_t size) {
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

  // Records experience `e` (one per call); its Status is the op's.
  static WriteQueue::Operation Record(Experience e) {
    return [e = std::move(e)](Store& store) -> Status {
      auto report = store.RecordExperiences("hexapod", {e});
      if (!report.ok()) return report.status();
      return report->stored == 1 ? Status::Ok() : Internal("not stored");
    };
  }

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
    auto store = MustOpen(path_);
    auto counts = store->Count("hexapod");
    EXPECT_TRUE(counts.ok());
    return counts.ok() ? counts->experiences : -1;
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

}  // namespace
}  // namespace bblib
