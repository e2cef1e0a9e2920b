// Cell codes: a 4-bit approximation of every slot's state bins and normalized means, and the
// pruned scan's filter on them (docs/query.md "Cell codes"). The idea is the VA-file's (Weber,
// Schek and Blott, VLDB 1998: in many dimensions no tree beats a scan, so scan a compact
// approximation and refine the few candidates it leaves): with 8 state features a block's
// bounding box reaches the near queries' threshold for 4-15 % of the blocks, but a slot's own
// cells, state and task together, for about one slot in a thousand.
//
// Codes. Per block and state feature the present bins [lo, hi] are cut into at most 15 cells
// of `width` = ceil((hi - lo + 1) / 15) consecutive bins from `base` = lo (a block's contexts
// are near each other, so most blocks have one bin per cell); code 15 marks a missing value.
// Per performance feature the normalized mean's cell is floor(15 v) clamped to 0..14 (cell 0
// reaches down to -infinity, cell 14 up to +infinity); 15 marks a feature without a mean.
//
// Layout of Block::codes: a header of state_features (int32 base, int32 width) pairs padded to
// kCodeHeaderAlign bytes, then state_features + performance_features columns of
// CodeColumnBytes(capacity) bytes; in a column, 32 slots per 16 bytes: byte i of chunk k holds
// slot 32k + i in its low and slot 32k + 16 + i in its high nibble.
//
// The filter (CellFilter): per query, each active feature's lower bound of its weighted error
// per cell, in units of u = (1 - cut) / kCellLimit where cut is the pruning threshold when the
// filter is prepared, rounded down to a byte (saturating at 255). A slot's summed state units
// a and task units b then bound Sim = Sim^State * Sim^Task <= (1 - a u_s)(1 - b u_t), and a
// slot can reach the cut (or any higher later one) only if a <= kCellLimit, b <= kCellLimit and
// a + b <= kCellLimit (2 - cut): the test the kernel makes 32 slots at a time (byte table
// lookups, saturating adds).
// Thread-safety: CellFilter is a per-query value; the codes are immutable like their Block.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/schema.h"
#include "query/block.h"
#include "query/prepared_query.h"

namespace bblib::query {

inline constexpr std::uint8_t kMissingCell = 15;
inline constexpr std::uint8_t kCellLimit = 200;
inline constexpr std::size_t kCodeHeaderAlign = 64;

inline std::size_t CodeHeaderBytes(std::size_t state_features) {
  return (state_features * 8 + kCodeHeaderAlign - 1) / kCodeHeaderAlign * kCodeHeaderAlign;
}
inline std::size_t CodeColumnBytes(std::uint32_t capacity) {
  return (std::size_t{capacity} + 31) / 32 * 16;
}

// Fills block.codes from `slots` (block.capacity and block.state_features set).
void EncodeCells(const std::vector<Slot>& slots,
                 const std::vector<PerformanceFeature>& performance, Block& block);

// A slot the filter lets through: its index in the block and its upper bound of the Sim of its
// configuration when it is e_max.
struct CellCandidate {
  std::uint32_t slot;
  float bound;
};

class CellFilter {
 public:
  // Prepares the per-query tables for `cut` (the threshold, less the rank tie), false when
  // the filter cannot help (cut <= 0: every slot would pass). `normalized` is the snapshot's
  // normalized bin centers, `state_features` the schema's count.
  bool Prepare(const PreparedQuery& query, const std::vector<std::vector<double>>& normalized,
               std::size_t state_features, double cut);

  // Appends to `out` the used slots of the block (size `size`) that pass the unit test, with
  // their bound (1 - a u_s)(1 - b u_t) + slack; `portable` forces the scalar kernel (tests).
  void Candidates(const BlockRef& block, std::uint32_t size, std::vector<CellCandidate>& out,
                  bool portable = false) const;

  // The state features' cells of the block for this query: luts[a] for active feature a.
  void BlockTables(const BlockRef& block, std::uint8_t (*luts)[16]) const;

  // Prefetches the columns the query reads.
  void Prefetch(const BlockRef& block) const;

 private:
  std::size_t features_ = 0;                   // schema state features
  std::vector<std::size_t> columns_;           // active state then task features' columns
  std::size_t state_active_ = 0;
  std::vector<std::vector<std::uint8_t>> state_units_;  // per active state feature, per bin
  std::vector<std::uint8_t> state_missing_;     // per active state feature
  std::vector<std::array<std::uint8_t, 16>> task_luts_;  // per active task feature
  double state_unit_ = 0, task_unit_ = 0;
  unsigned sum_limit_ = 255;  // on the saturated sum of a slot's state and task units
};

}  // namespace bblib::query
