#include "server/store_follower.h"

#include <pthread.h>

#include <cstdio>
#include <utility>

namespace bblib {

Result<std::unique_ptr<StoreFollower>> StoreFollower::Open(const std::string& location,
                                                           std::chrono::milliseconds interval,
                                                           std::int64_t synced) {
  if (interval.count() <= 0) return InvalidArgument("the follow interval must be positive");
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  options.display_name = OpenOptions::kServerDisplayName;  // answers name no path or URL
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<Store> store, OpenStore(location, options));
  return std::unique_ptr<StoreFollower>(new StoreFollower(std::move(store), interval, synced));
}

StoreFollower::StoreFollower(std::unique_ptr<Store> store, std::chrono::milliseconds interval,
                             std::int64_t synced)
    : store_(std::move(store)), interval_(interval), synced_(synced) {}

void StoreFollower::Start(CatchUp catch_up) {
  if (thread_.joinable()) return;
  catch_up_ = std::move(catch_up);
  thread_ = std::thread([this] { Run(); });
}

StoreFollower::~StoreFollower() { Stop(); }

void StoreFollower::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void StoreFollower::Run() {
  (void)pthread_setname_np(pthread_self(), "bblib-follower");  // for top -H, perf and gdb
  bool failing = false;  // report the first failure of a streak only
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (wake_.wait_for(lock, interval_, [&] { return stopping_; })) return;
    }
    Result<std::int64_t> counter = store_->ChangeCounter();
    Status status = counter.status();
    if (counter.ok() && *counter > synced_.load()) {
      catch_ups_.fetch_add(1);
      status = catch_up_(*counter);
    }
    if (!status.ok() && !failing) {
      std::fprintf(stderr, "bblib serve: cannot follow %s (will retry): %s\n",
                   store_->location().c_str(), status.ToString().c_str());
    } else if (status.ok() && failing) {
      std::fprintf(stderr, "bblib serve: following %s again\n", store_->location().c_str());
    }
    failing = !status.ok();
  }
}

}  // namespace bblib
