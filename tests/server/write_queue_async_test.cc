// WriteQueue::SubmitAsync on a real SQLite library file: the caller does not wait; each
// operation's callback runs once, on the answer thread, after its batch's commit and commit
// hook, in the batch's order, with the operation's own Status; Stop runs every callback of what
// it drains before it returns, and later writes are refused without a callback. GatherPolicy
// does not wait for SubmitAsync's writers (they are answered later, one by one).
#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/write_queue.h"
#include "tests/server/write_queue_fixture.h"
#include "tests/storage/store_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace bblib {
namespace {

using testing::MustOpen;
using testing::Populate;
using testing::RandomExperiences;
using testing::TempDir;

class WriteQueueAsyncTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.File("library.db");
    auto store = MustOpen(path_);
    ASSERT_NE(store, nullptr);
    Populate(*store);
    OpenOptions open;
    open.hold_writer_lock = true;
    queue_ = std::make_unique<WriteQueue>(
        MustOpen(path_, open), WriteQueueOptions{},
        [this](Store&, bool, std::size_t, std::chrono::nanoseconds) { commits_.fetch_add(1); },
        nullptr);
  }

  // Blocks the writer in an operation until the returned promise is set.
  std::promise<void> Block() {
    std::promise<void> gate;
    std::promise<void> running;
    auto gate_future = gate.get_future().share();
    EXPECT_TRUE(queue_
                    ->SubmitAsync(
                        [gate_future, &running](Store&) {
                          running.set_value();
                          gate_future.wait();
                          return Status::Ok();
                        },
                        [](Status) {})
                    .ok());
    running.get_future().wait();
    return gate;
  }

  static WriteQueue::Operation Record(Experience e) { return testing::RecordOne(std::move(e)); }

  std::int64_t StoredExperiences() {
    queue_.reset();  // closes the write connection
    return testing::StoredExperiences(path_);
  }

  TempDir dir_;
  std::string path_;
  std::unique_ptr<WriteQueue> queue_;
  std::atomic<int> commits_{0};
};

// One outcome of a callback: its Status, the commits seen when it ran, and its thread's name.
struct Outcome {
  Status status;
  int commits = -1;
  std::string thread;
};

std::string ThreadName() {
  char name[32] = {};
  (void)pthread_getname_np(pthread_self(), name, sizeof(name));
  return name;
}

TEST_F(WriteQueueAsyncTest, CallbacksRunAfterTheCommitInOrderWithEachOperationsStatus) {
  std::promise<void> gate = Block();
  constexpr int kOps = 10;
  std::vector<Experience> experiences = RandomExperiences(23, kOps, "a", "test");
  for (int i = 1; i < kOps; i += 3) experiences[static_cast<std::size_t>(i)].configuration = "nope";
  std::mutex mutex;
  std::vector<int> order;
  std::vector<Outcome> outcomes(kOps);
  std::atomic<int> done{0};
  for (int i = 0; i < kOps; ++i) {
    auto k = static_cast<std::size_t>(i);
    ASSERT_TRUE(queue_
                    ->SubmitAsync(Record(experiences[k]),
                                  [&, i, k](Status status) {
                                    outcomes[k] = {std::move(status), commits_.load(), ThreadName()};
                                    std::lock_guard<std::mutex> lock(mutex);
                                    order.push_back(i);
                                    done.fetch_add(1);
                                  })
                    .ok());
  }
  // SubmitAsync returned at once: nothing of the batch is answered while the writer is blocked.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(done.load(), 0);
  gate.set_value();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (done.load() < kOps && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(done.load(), kOps);
  std::vector<int> expected(kOps);
  for (int i = 0; i < kOps; ++i) expected[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(order, expected);
  for (int i = 0; i < kOps; ++i) {
    const Outcome& o = outcomes[static_cast<std::size_t>(i)];
    if (i % 3 == 1) {
      EXPECT_EQ(o.status.code(), StatusCode::kUnprocessable) << i;
    } else {
      EXPECT_TRUE(o.status.ok()) << i << ": " << o.status.ToString();
    }
    EXPECT_EQ(o.commits, 2) << i;  // the blocker's batch, then theirs: after its commit hook
    EXPECT_EQ(o.thread, "bblib-answer") << i;
  }
  EXPECT_EQ(StoredExperiences(), kOps - 3);  // the failed ones were rolled back alone
}

TEST_F(WriteQueueAsyncTest, StopRunsEveryCallbackOfWhatItDrainsAndRefusesLaterWrites) {
  std::promise<void> gate = Block();
  constexpr int kOps = 6;
  std::vector<Experience> experiences = RandomExperiences(29, kOps, "s", "test");
  std::atomic<int> ok{0};
  for (const auto& e : experiences) {
    ASSERT_TRUE(queue_->SubmitAsync(Record(e), [&](Status s) { ok.fetch_add(s.ok() ? 1 : 0); }).ok());
  }
  std::thread stopper([&] { queue_->Stop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // Stop marks the queue stopping
  gate.set_value();
  stopper.join();
  EXPECT_EQ(ok.load(), kOps);  // every callback ran before Stop returned
  bool called = false;
  Status late = queue_->SubmitAsync([](Store&) { return Status::Ok(); },
                                    [&](Status) { called = true; });
  EXPECT_EQ(late.code(), StatusCode::kUnavailable);
  EXPECT_FALSE(called);
  EXPECT_EQ(StoredExperiences(), kOps);
}

TEST_F(WriteQueueAsyncTest, AMixedBatchWakesItsWaitersAndRunsItsCallbacks) {
  std::promise<void> gate = Block();
  std::vector<Experience> experiences = RandomExperiences(31, 4, "m", "test");
  std::atomic<int> callbacks{0};
  ASSERT_TRUE(queue_->SubmitAsync(Record(experiences[0]), [&](Status s) {
    if (s.ok()) callbacks.fetch_add(1);
  }).ok());
  auto waiter = std::async(std::launch::async, [&] { return queue_->Submit(Record(experiences[1])); });
  while (queue_->queued() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(queue_->SubmitAsync(Record(experiences[2]), [&](Status s) {
    if (s.ok()) callbacks.fetch_add(1);
  }).ok());
  gate.set_value();
  EXPECT_TRUE(waiter.get().ok());
  queue_->Stop();
  EXPECT_EQ(callbacks.load(), 2);
  EXPECT_EQ(StoredExperiences(), 3);
}

TEST(GatherPolicyAsyncTest, WritersAnsweredLaterAreNotWaitedFor) {
  GatherPolicy policy(std::chrono::microseconds(5000));
  // A batch of 32 SubmitAsync operations: none returns right after the commit (0 returning).
  policy.Committed(0, std::chrono::milliseconds(5), std::chrono::milliseconds(1), 3);
  EXPECT_EQ(policy.expected(), 3u);
  EXPECT_EQ(policy.Wait(3), GatherPolicy::Duration{0});  // what is queued is the batch
}

}  // namespace
}  // namespace bblib
