// ReadPool: a fixed set of read-only Store connections shared by request threads. Acquire()
// blocks until one is free and returns a lease that gives it back when destroyed. SQLite in
// WAL mode lets these readers run while the writer commits. Thread-safe.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "storage/store.h"

namespace bblib {

class ReadPool {
 public:
  class Lease {
   public:
    Lease(ReadPool* pool, std::unique_ptr<Store> store) : pool_(pool), store_(std::move(store)) {}
    Lease(Lease&&) = default;
    ~Lease() {
      if (store_) pool_->Release(std::move(store_));
    }
    Store& operator*() { return *store_; }
    Store* operator->() { return store_.get(); }

   private:
    ReadPool* pool_;
    std::unique_ptr<Store> store_;
  };

  // Opens `size` read-only connections to `location`.
  static Result<std::unique_ptr<ReadPool>> Open(const std::string& location, std::size_t size);

  Lease Acquire();

 private:
  void Release(std::unique_ptr<Store> store);

  std::mutex mutex_;
  std::condition_variable available_;
  std::vector<std::unique_ptr<Store>> free_;
};

}  // namespace bblib
