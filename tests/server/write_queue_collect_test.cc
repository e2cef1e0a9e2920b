// WriteQueue through a store that keeps Store::WriteBatchFrom's default (collect every
// operation, then WriteBatch), as PostgreSQL does, on a real SQLite library
// (tests/server/forwarding_store.h). Several operations per batch, each with its own
// experience and its own output: after close and reopen, every operation's own experience is
// stored exactly as submitted, and each one's Status and output are its own. A queue that
// hands the store one wrapper around "the current operation" (abf5ba6, fixed in 0293254) runs
// the last operation of each collected batch N times and fails both tests.
#include <chrono>
#include <cstdio>
#include <future>
#include <map>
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

// An experience's stored content as text (ids, configuration, setup, source, outcome, values;
// not the commit time or origin, which the store sets).
std::string Content(const Experience& e) {
  std::string out = e.experience_id + " " + e.configuration + " " + e.setup + " " + e.source +
                    " " + OutcomeName(e.outcome);
  char number[64];
  for (double v : e.state) {
    std::snprintf(number, sizeof(number), " %.17g", v);
    out += number;
  }
  for (const auto& p : e.performance) {
    std::snprintf(number, sizeof(number), " %.17g/%.17g", p.mean, p.std);
    out += number;
  }
  return out;
}

class WriteQueueCollectTest : public ::testing::Test {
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
    auto forwarding = std::make_unique<ForwardingStore>(MustOpen(path_, open));
    store_ = forwarding.get();
    queue_ = std::make_unique<WriteQueue>(std::move(forwarding), options, nullptr, nullptr);
  }

  // Records `e`; `stored` is the op's own output (its report's count of new experiences).
  static WriteQueue::Operation Record(Experience e, int* stored) {
    return [e = std::move(e), stored](Store& store) -> Status {
      auto report = store.RecordExperiences("hexapod", {e});
      if (!report.ok()) return report.status();
      *stored = static_cast<int>(report->stored);
      return Status::Ok();
    };
  }

  // The experiences stored, by id, read after close and reopen (ends the queue).
  std::map<std::string, std::string> Stored() {
    queue_->Stop();
    collected_ = store_->collected_batches();
    queue_.reset();
    store_ = nullptr;
    auto store = MustOpen(path_);
    auto content = store->Read("hexapod");
    EXPECT_TRUE(content.ok()) << content.status().ToString();
    std::map<std::string, std::string> out;
    if (!content.ok() || content->casebases.empty()) return out;
    for (const auto& e : content->casebases[0].experiences) out[e.experience_id] = Content(e);
    return out;
  }

  TempDir dir_;
  std::string path_;
  ForwardingStore* store_ = nullptr;  // owned by queue_
  std::unique_ptr<WriteQueue> queue_;
  std::vector<std::size_t> collected_;  // the batch sizes the default WriteBatchFrom collected
};

TEST_F(WriteQueueCollectTest, EveryOperationOfACollectedBatchStoresItsOwnExperience) {
  StartQueue(WriteQueueOptions{});
  // A first operation that blocks the writer (inside WriteBatch, after its batch of one was
  // collected), so the next twelve queue up and form one batch.
  std::promise<void> running, gate;
  auto blocker = std::async(std::launch::async, [&] {
    return queue_->Submit([&](Store&) {
      running.set_value();
      gate.get_future().wait();
      return Status::Ok();
    });
  });
  running.get_future().wait();
  constexpr int kOps = 12;
  std::vector<Experience> experiences = RandomExperiences(17, kOps, "f", "test");
  // Every third one names an unknown configuration: refused, rolled back alone.
  for (int i = 1; i < kOps; i += 3) experiences[static_cast<std::size_t>(i)].configuration = "nope";
  std::vector<Status> statuses(kOps);
  std::vector<int> stored(kOps, -1);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < kOps; ++k) {
    threads.emplace_back([&, k] { statuses[k] = queue_->Submit(Record(experiences[k], &stored[k])); });
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (queue_->queued() < kOps && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(queue_->queued(), static_cast<std::size_t>(kOps));
  gate.set_value();
  for (auto& t : threads) t.join();
  EXPECT_TRUE(blocker.get().ok());

  std::map<std::string, std::string> expected;
  for (int i = 0; i < kOps; ++i) {
    auto k = static_cast<std::size_t>(i);
    if (i % 3 == 1) {
      EXPECT_EQ(statuses[k].code(), StatusCode::kUnprocessable) << i << ": " << statuses[k].ToString();
      EXPECT_EQ(stored[k], -1) << i;
    } else {
      EXPECT_TRUE(statuses[k].ok()) << i << ": " << statuses[k].ToString();
      EXPECT_EQ(stored[k], 1) << i << ": the op's own output";
      expected[experiences[k].experience_id] = Content(experiences[k]);
    }
  }
  EXPECT_EQ(Stored(), expected);
  // The default WriteBatchFrom ran: a batch of the blocker, then one of all twelve.
  EXPECT_EQ(collected_, (std::vector<std::size_t>{1, kOps}));
}

TEST_F(WriteQueueCollectTest, ConcurrentWritersEachFindTheirOwnExperiencesStored) {
  WriteQueueOptions options;
  options.max_wait = std::chrono::microseconds(2000);  // gather several writers per batch
  options.max_batch = 6;
  StartQueue(options);
  constexpr int kWriters = 8;
  constexpr int kEach = 10;
  std::vector<std::vector<Experience>> experiences;
  for (int w = 0; w < kWriters; ++w) {
    experiences.push_back(RandomExperiences(static_cast<std::uint64_t>(100 + w), kEach,
                                            "w" + std::to_string(w) + "-", "test"));
  }
  std::vector<std::string> problems[kWriters];
  std::vector<std::thread> threads;
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      for (const auto& e : experiences[static_cast<std::size_t>(w)]) {
        int stored = -1;
        Status status = queue_->Submit(Record(e, &stored));
        if (!status.ok() || stored != 1) {
          problems[w].push_back(e.experience_id + ": " + status.ToString() + " stored " +
                                std::to_string(stored));
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& p : problems) EXPECT_TRUE(p.empty()) << p.front();
  std::map<std::string, std::string> expected;
  for (const auto& list : experiences) {
    for (const auto& e : list) expected[e.experience_id] = Content(e);
  }
  EXPECT_EQ(Stored(), expected);
  std::size_t largest = 0, total = 0;
  for (std::size_t n : collected_) {
    largest = std::max(largest, n);
    total += n;
  }
  EXPECT_EQ(total, static_cast<std::size_t>(kWriters * kEach));
  EXPECT_GT(largest, 1u) << "no batch of several operations: the test would not show the bug";
}

}  // namespace
}  // namespace bblib
