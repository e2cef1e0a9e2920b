// BlockList: the blocks holding one configuration's evaluations (Snapshot::config_blocks), a
// small vector with room for kInline block indices in place, so that the exact phase reads the
// usual configuration's blocks (a few) without following a second pointer. Value type; not
// thread-safe to modify, safe to read from many threads once published.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace bblib::query {

class BlockList {
 public:
  static constexpr std::size_t kInline = 4;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const std::uint32_t* begin() const { return size_ <= kInline ? inline_.data() : more_.data(); }
  const std::uint32_t* end() const { return begin() + size_; }

  void push_back(std::uint32_t block) {
    if (size_ < kInline) {
      inline_[size_] = block;
    } else {
      if (size_ == kInline) more_.assign(inline_.begin(), inline_.end());
      more_.push_back(block);
    }
    ++size_;
  }

  // Removes every entry equal to `block` (order of the others kept).
  void Erase(std::uint32_t block) {
    std::vector<std::uint32_t> kept;
    for (std::uint32_t b : *this) {
      if (b != block) kept.push_back(b);
    }
    size_ = 0;
    more_.clear();
    for (std::uint32_t b : kept) push_back(b);
  }

 private:
  std::uint32_t size_ = 0;
  std::array<std::uint32_t, kInline> inline_{};
  std::vector<std::uint32_t> more_;  // all entries once there are more than kInline
};

}  // namespace bblib::query
