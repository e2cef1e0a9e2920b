// BlockScans: the whole-block fp32 scans that the exact phase of one query shares between the
// configurations it evaluates (query/exact.h), and the order in which it visits blocks. Internal
// to query/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include "query/prepared_query.h"
#include "query/snapshot.h"

namespace bblib::query {

// Whole-block fp32 scans (ScanBlock) for the exact phase, kept for one query on one thread: a
// configuration tried in many contexts has several runs in most blocks it is in, and the
// configurations of such a library share those blocks, so each block is scanned once per query
// with the vectorized kernel instead of run by run. Not thread-safe: one per querying thread.
class BlockScans {
 public:
  // Forgets the previous query's scans.
  void Begin(const Snapshot& snapshot);
  // The scan values of block `b`'s slots under `query` (ScanBlock without lanes).
  const float* Get(const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t b) {
    float max;
    return Get(snapshot, query, b, &max);
  }
  // The same, with ScanBlock's return value (the scan's maximum) in `*max`: the query's seed
  // blocks are scanned here, so that the exact phase, which visits the best blocks first,
  // finds their scans made.
  const float* Get(const Snapshot& snapshot, const PreparedQuery& query, std::uint32_t b,
                   float* max);
  // The i-th block of the snapshot in the exact phase's visiting order (highest `block_bound`
  // first, then the lowest index), with its bound in `*bound`; false past the last block. Made
  // on first use in a query and extended as far as asked (a heap of every block's bound), so
  // that configurations with runs in most blocks share one order instead of each making a heap
  // of its own blocks (a library of ten configurations tried in a thousand contexts: 79 blocks
  // each, of which the first six or so are visited).
  bool Ordered(std::size_t i, const std::function<float(std::uint32_t)>& block_bound,
               std::uint32_t* block, double* bound);

 private:
  std::uint32_t epoch_ = 0;
  std::size_t block_count_ = 0;
  bool order_made_ = false;
  std::vector<std::uint64_t> order_heap_, ordered_;  // BlockKey
  std::vector<std::uint32_t> stamp_, slice_;  // per block: scanned in this epoch, into slice
  std::vector<std::vector<float>> slices_;    // reused across queries; never reallocated
  std::vector<float> maxima_;                 // per slice, ScanBlock's return value
  std::size_t used_ = 0;
};

// A block in the exact phase's visiting order as one integer: its bound's bits, mapped so that
// they order as the float does (negatives inverted, positives above them; -0 counts as +0),
// above the complement of its index, so that the heaps compare integers: a higher bound
// first, then the lower index.
inline std::uint64_t BlockKey(float bound, std::uint32_t block) {
  const float value = bound + 0.0f;  // -0 becomes +0
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  bits = (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
  return (std::uint64_t{bits} << 32) | (0xFFFFFFFFu - block);
}

inline float KeyBound(std::uint64_t key) {
  auto bits = static_cast<std::uint32_t>(key >> 32);
  bits = (bits & 0x80000000u) != 0 ? bits & 0x7FFFFFFFu : ~bits;
  float bound;
  std::memcpy(&bound, &bits, sizeof(bound));
  return bound;
}

inline std::uint32_t KeyBlock(std::uint64_t key) {
  return 0xFFFFFFFFu - static_cast<std::uint32_t>(key & 0xFFFFFFFFu);
}

}  // namespace bblib::query
