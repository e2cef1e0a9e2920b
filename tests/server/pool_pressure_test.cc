// PoolPressure (server/http_answers.h): the closes owed to connections that wait for a worker,
// one per waiting connection, a new one when the last is stale, none left over once nobody
// waits. (KeepAliveTest covers it through a running server.)
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "server/http_answers.h"

namespace bblib {
namespace {

using Clock = std::chrono::steady_clock;

TEST(PoolPressureTest, OneCloseIsOwedPerWaitingConnectionAndAStaleOneIsRenewed) {
  constexpr auto kStale = std::chrono::milliseconds(1000);
  PoolPressure pressure(kStale);
  EXPECT_FALSE(pressure.TakeClose());  // nobody waits
  pressure.Enqueued();
  auto taken = Clock::now();
  EXPECT_TRUE(pressure.TakeClose());
  // The checks that no further close is granted hold only within `kStale` of the last one (a
  // test thread descheduled that long would see the stale renewal, which is right then).
  const auto fresh = [&] { return Clock::now() - taken < kStale / 2; };
  bool refused = !pressure.TakeClose();
  if (fresh()) {
    EXPECT_TRUE(refused) << "a second close for one waiting connection";
  }
  pressure.Enqueued();
  taken = Clock::now();
  EXPECT_TRUE(pressure.TakeClose());  // a second waiting connection: a second close
  refused = !pressure.TakeClose();
  if (fresh()) {
    EXPECT_TRUE(refused);
  }
  // Both closed workers are still busy (a slow reader): after kStale one more close.
  std::this_thread::sleep_for(kStale + std::chrono::milliseconds(100));
  taken = Clock::now();
  EXPECT_TRUE(pressure.TakeClose());
  refused = !pressure.TakeClose();
  if (fresh()) {
    EXPECT_TRUE(refused) << "a stale close renews one close, not many";
  }
  // Both waiting connections got workers: nothing is owed, and the extra close is not left
  // over to refuse the next waiting connection its close.
  pressure.Started();
  pressure.Started();
  EXPECT_EQ(pressure.waiting(), 0);
  pressure.Enqueued();
  const bool granted = pressure.TakeClose();
  if (fresh()) {
    EXPECT_TRUE(granted) << "a close left over from the stale renewal";
  }
}

}  // namespace
}  // namespace bblib
