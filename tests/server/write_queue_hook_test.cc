// WriteQueue's on_answered hook (the server frees the snapshots a batch replaced there): it runs
// once per batch, never before that batch's commit hook, also when the writer then goes idle
// (a lone writer's batch does not wait for the next one), and for the last batch before Stop
// returns. The commit hook's commit time: the store's own time for the batch, without the
// operations' time.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/write_queue.h"
#include "tests/server/forwarding_store.h"
#include "tests/storage/store_fixtures.h"

namespace bblib {
namespace {

using testing::ForwardingStore;
using testing::MustOpen;
using testing::Populate;
using testing::RandomExperiences;
using testing::TempDir;

struct Counters {
  std::atomic<int> commits{0};
  std::atomic<int> answered{0};
  std::atomic<int> ahead{0};  // hooks that ran before their batch's commit hook
};

std::unique_ptr<WriteQueue> StartQueue(const std::string& path, WriteQueueOptions options,
                                       Counters* counters) {
  OpenOptions open;
  open.hold_writer_lock = true;
  return std::make_unique<WriteQueue>(
      MustOpen(path, open), options,
      [counters](Store&, bool, std::size_t, std::chrono::nanoseconds) {
        counters->commits.fetch_add(1);
      },
      nullptr,
      [counters] {
        int n = counters->answered.fetch_add(1) + 1;
        if (n > counters->commits.load()) counters->ahead.fetch_add(1);
      });
}

WriteQueue::Operation Record(Experience e) {
  return [e = std::move(e)](Store& store) -> Status {
    return store.RecordExperiences("hexapod", {e}).status();
  };
}

TEST(WriteQueueHookTest, EveryBatchRunsItsAnsweredHookOnceAfterItsCommit) {
  TempDir dir;
  const std::string path = dir.File("library.db");
  Populate(*MustOpen(path));
  Counters counters;
  WriteQueueOptions options;
  options.max_wait = std::chrono::microseconds(1000);
  options.max_batch = 5;
  auto queue = StartQueue(path, options, &counters);
  constexpr int kWriters = 8;
  constexpr int kEach = 15;
  std::vector<std::thread> threads;
  std::atomic<int> failed{0};
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      for (auto& e : RandomExperiences(static_cast<std::uint64_t>(50 + w), kEach,
                                       "h" + std::to_string(w) + "-", "test")) {
        if (!queue->Submit(Record(std::move(e))).ok()) failed.fetch_add(1);
      }
    });
  }
  for (auto& t : threads) t.join();
  queue->Stop();
  EXPECT_EQ(failed.load(), 0);
  EXPECT_GT(counters.commits.load(), 1);
  EXPECT_EQ(counters.answered.load(), counters.commits.load());
  EXPECT_EQ(static_cast<std::uint64_t>(counters.commits.load()), queue->batches());
  EXPECT_EQ(counters.ahead.load(), 0);
}

TEST(WriteQueueHookTest, ALoneBatchRunsItsHookWhenTheWriterGoesIdle) {
  TempDir dir;
  const std::string path = dir.File("library.db");
  Populate(*MustOpen(path));
  Counters counters;
  auto queue = StartQueue(path, WriteQueueOptions{}, &counters);
  ASSERT_TRUE(queue->Submit(Record(RandomExperiences(3, 1, "lone", "test")[0])).ok());
  // No other operation comes: the hook runs before the writer waits, not at the next batch.
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (counters.answered.load() < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(counters.answered.load(), 1);
  EXPECT_EQ(counters.commits.load(), 1);
  queue->Stop();
  EXPECT_EQ(counters.answered.load(), 1);
}

// A store whose batches take kCommitDelay beyond their operations, as a slow disk's COMMIT
// does (ForwardingStore collects the operations and runs them in WriteBatch).
constexpr auto kCommitDelay = std::chrono::milliseconds(40);
class SlowCommitStore : public ForwardingStore {
 public:
  using ForwardingStore::ForwardingStore;
  Result<std::vector<Status>> WriteBatch(
      const std::vector<std::function<Status(Store&)>>& ops) override {
    auto results = ForwardingStore::WriteBatch(ops);
    std::this_thread::sleep_for(kCommitDelay);
    return results;
  }
};

TEST(WriteQueueHookTest, TheCommitTimeIsTheBatchsOwnTimeWithoutItsOperations) {
  TempDir dir;
  const std::string path = dir.File("library.db");
  Populate(*MustOpen(path));
  OpenOptions open;
  open.hold_writer_lock = true;
  std::vector<std::chrono::nanoseconds> times;  // written by the writer, read after Stop
  WriteQueue queue(std::make_unique<SlowCommitStore>(MustOpen(path, open)), WriteQueueOptions{},
                   [&times](Store&, bool committed, std::size_t, std::chrono::nanoseconds t) {
                     if (committed) times.push_back(t);
                   },
                   nullptr);
  // One operation that takes 200 ms itself: the commit time counts the store's 40 ms, not it.
  constexpr auto kOperation = std::chrono::milliseconds(200);
  Experience e = RandomExperiences(7, 1, "slow-", "test")[0];
  Status status = queue.Submit([&e, kOperation](Store& store) -> Status {
    std::this_thread::sleep_for(kOperation);
    return store.RecordExperiences("hexapod", {e}).status();
  });
  queue.Stop();
  ASSERT_TRUE(status.ok()) << status.ToString();
  ASSERT_EQ(times.size(), 1u);
  EXPECT_GE(times[0], kCommitDelay);
  EXPECT_LT(times[0], kOperation);
}

}  // namespace
}  // namespace bblib
