#include "server/read_pool.h"

namespace bblib {

Result<std::unique_ptr<ReadPool>> ReadPool::Open(const std::string& location, std::size_t size) {
  auto pool = std::make_unique<ReadPool>();
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  options.display_name = OpenOptions::kServerDisplayName;  // answers name no path or URL
  for (std::size_t i = 0; i < size; ++i) {
    auto store = OpenStore(location, options);
    if (!store.ok()) return store.status();
    pool->free_.push_back(std::move(store).value());
  }
  return pool;
}

ReadPool::Lease ReadPool::Acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  available_.wait(lock, [&] { return !free_.empty(); });
  std::unique_ptr<Store> store = std::move(free_.back());
  free_.pop_back();
  return Lease(this, std::move(store));
}

void ReadPool::Release(std::unique_ptr<Store> store) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(store));
  }
  available_.notify_one();
}

}  // namespace bblib
