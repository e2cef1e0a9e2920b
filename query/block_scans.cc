#include "query/block_scans.h"

#include <algorithm>
#include <vector>

#include "query/scan.h"

namespace bblib::query {

void BlockScans::Begin(const Snapshot& snapshot) {
  if (stamp_.size() < snapshot.block_count()) {
    stamp_.resize(snapshot.block_count(), 0);
    slice_.resize(snapshot.block_count(), 0);
  }
  if (++epoch_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    epoch_ = 1;
  }
  used_ = 0;
  block_count_ = snapshot.block_count();
  order_made_ = false;
}

bool BlockScans::Ordered(std::size_t i, const std::function<float(std::uint32_t)>& block_bound,
                         std::uint32_t* block, double* bound) {
  if (!order_made_) {
    order_made_ = true;
    order_heap_.clear();
    ordered_.clear();
    for (std::uint32_t b = 0; b < block_count_; ++b) order_heap_.push_back(BlockKey(block_bound(b), b));
    std::make_heap(order_heap_.begin(), order_heap_.end());
  }
  while (ordered_.size() <= i && !order_heap_.empty()) {
    std::pop_heap(order_heap_.begin(), order_heap_.end());
    ordered_.push_back(order_heap_.back());
    order_heap_.pop_back();
  }
  if (i >= ordered_.size()) return false;
  *bound = KeyBound(ordered_[i]);
  *block = KeyBlock(ordered_[i]);
  return true;
}

const float* BlockScans::Get(const Snapshot& snapshot, const PreparedQuery& query,
                             std::uint32_t b, float* max) {
  if (stamp_[b] == epoch_) {
    *max = maxima_[slice_[b]];
    return slices_[slice_[b]].data();
  }
  if (used_ == slices_.size()) {
    slices_.emplace_back();
    maxima_.push_back(0);
  }
  std::vector<float>& slice = slices_[used_];
  const BlockRef& ref = snapshot.refs()[b];
  if (slice.size() < ref.capacity) slice.resize(ref.capacity);
  *max = ScanBlock(ref, *snapshot.blocks()[b], query, slice.data());
  maxima_[used_] = *max;
  stamp_[b] = epoch_;
  slice_[b] = static_cast<std::uint32_t>(used_++);
  return slice.data();
}

}  // namespace bblib::query
