// A persistent vector: elements live in fixed-size chunks held by shared_ptr, so copying the
// vector copies only the chunk pointers and a modified copy duplicates only the chunks it
// writes (copy on write). The snapshot uses it for per-configuration data so that an update
// costs O(chunks touched), not O(configurations). Thread-compatible: a published (const)
// ChunkedVector may be read from many threads; a copy is modified by one thread.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "core/check.h"

namespace bblib::query {

template <typename T, std::size_t kChunk>
class ChunkedVector {
 public:
  std::size_t size() const { return size_; }

  const T& operator[](std::size_t i) const { return (*chunks_[i / kChunk])[i % kChunk]; }

  // Replaces element i, copying its chunk first unless this copy already owns it.
  void Set(std::size_t i, T value) {
    BBLIB_CHECK(i < size_);
    (*Chunk(i / kChunk))[i % kChunk] = std::move(value);
  }

  void PushBack(T value) {
    if (size_ % kChunk == 0) {
      chunks_.push_back(std::make_shared<std::vector<T>>());
      chunks_.back()->reserve(kChunk);
      owned_.push_back(true);
    }
    Chunk(chunks_.size() - 1)->push_back(std::move(value));
    ++size_;
  }

  // Forgets which chunks this copy wrote: call before publishing, so that a later copy of it
  // copies a chunk before writing to it.
  void Seal() { owned_.assign(chunks_.size(), false); }

 private:
  std::vector<T>* Chunk(std::size_t c) {
    if (!owned_[c]) {
      chunks_[c] = std::make_shared<std::vector<T>>(*chunks_[c]);
      owned_[c] = true;
    }
    return chunks_[c].get();
  }
  std::vector<std::shared_ptr<std::vector<T>>> chunks_;
  std::vector<bool> owned_;
  std::size_t size_ = 0;
};

}  // namespace bblib::query
