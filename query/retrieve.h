// Retrieve: the case-based-reasoning query of SPEC section 4 on one snapshot.
//
//   Result<Answer> answer = Retrieve(*snapshot, request);
//
// How (docs/query.md): an fp32 scan over the snapshot's blocks bounds each configuration's
// Sim^State from above; configurations whose bound can still reach the current k-th survivor
// (Sim <= Sim^State) are evaluated exactly in double (query/exact.h), and with block pruning
// whole blocks whose bounding box cannot reach it are skipped. Both prunings are exact: the
// answer equals that of a full evaluation, whatever the order, and is the same byte for byte
// for the same snapshot content, request and seed.
// Thread-safety: pure function of its arguments; any number of threads may call it at once.
// Failure: kInvalidArgument / kUnprocessable for a request that does not fit the schema
// (query/prepared_query.h); "no candidate" is not an error but an answer without choice.
#pragma once

#include <cstddef>

#include "core/query_request.h"
#include "core/status.h"
#include "query/snapshot.h"

namespace bblib::query {

struct RetrieveOptions {
  bool block_pruning = true;  // skip blocks by bounding box (off: scan every block)
  // Below this many blocks per queried state feature the full scan is used even with
  // block_pruning: bounding boxes, seeds and lanes cost more than reading a small snapshot,
  // and more so the more features the boxes have (docs/query.md "Small snapshots"). 0 prunes
  // at any size (the tests of the pruned path).
  std::size_t min_blocks_to_prune_per_feature = 24;
  // With pruning, read the blocks the boxes cannot exclude as 4-bit cell codes first
  // (query/cell_codes.h); off: their lanes' fp32 values (the pruning of session 4).
  bool cell_filter = true;
  bool portable_cells = false;  // the cell filter's scalar kernel even where AVX2 is present
};

// What a query did, for benchmarks and tests.
struct RetrieveStats {
  std::size_t blocks_scanned = 0;
  std::size_t blocks_skipped = 0;
  std::size_t lanes_scanned = 0;  // with pruning: lanes of kLane slots read in scanned blocks
  std::size_t lanes_skipped = 0;  // and those their lane box excluded
  std::size_t configurations_evaluated = 0;  // exactly, in double
  std::size_t cell_blocks = 0;      // blocks read as cell codes (within blocks_scanned)
  std::size_t cell_candidates = 0;  // slots of those that passed the cell filter
};

Result<Answer> Retrieve(const Snapshot& snapshot, const QueryRequest& request,
                        const RetrieveOptions& options = {}, RetrieveStats* stats = nullptr);

}  // namespace bblib::query
