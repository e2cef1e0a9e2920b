// The cell filter (query/cell_codes.h) on its own: every slot whose exact product
// max(Sim_e, 0) * max(Sim^Task_e, 0) reaches the cut is let through with a bound at least that
// product, and the AVX2 and scalar kernels agree slot for slot.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "query/cell_codes.h"
#include "query/exact.h"
#include "query/prepared_query.h"
#include "query/snapshot.h"
#include "random_library.h"

namespace bblib::testing {
namespace {

TEST(CellCodesTest, EverySlotThatCanReachTheCutPassesWithABoundAboveItsProduct) {
  std::size_t checked = 0, reaching = 0, passed = 0, slots = 0;
  // The AVX2 kernel reads two 32-slot chunks per step: blocks with an odd and an even number
  // of chunks must both be checked against the scalar kernel.
  std::size_t odd_chunk_blocks = 0, even_chunk_blocks = 0;
  for (double missing_rate : {0.0, 0.2}) {
    RandomLibraryOptions options;
    options.configurations = 300;
    options.missing_rate = missing_rate;
    for (bool coarse : {false, true}) {
      options.coarse = coarse;
      RandomLibrary lib = MakeRandomLibrary(coarse ? 5 : 6, options);
      auto snapshot =
          query::Snapshot::Build(lib.schema, lib.configurations, lib.behaviors, lib.evaluations);
      ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
      const query::Snapshot& s = **snapshot;
      for (int i = 0; i < 30; ++i) {
        QueryRequest request = MakeRandomQuery(300 + static_cast<std::uint64_t>(i), lib.schema);
        // Half the queries at a stored evaluation's context and means: cuts near 1.
        const EvaluationRecord& e = lib.evaluations[static_cast<std::size_t>(i) * 31 %
                                                    lib.evaluations.size()];
        for (auto& term : request.state) {
          if (i % 2 == 0 && e.context.bins[term.feature] != Context::kMissing) {
            term.value = e.context.Value(lib.schema, term.feature);
          }
        }
        auto prepared = query::PrepareQuery(request, s.schema(), s.setups());
        ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
        for (double cut : {0.3, 0.8, 0.95, 0.995}) {
          query::CellFilter filter;
          if (!filter.Prepare(*prepared, s.normalized(), s.schema().state.size(), cut)) {
            EXPECT_TRUE(prepared->state_features.empty());
            continue;
          }
          for (std::uint32_t b = 0; b < s.block_count(); ++b) {
            const query::Block& block = *s.blocks()[b];
            ++(query::CodeColumnBytes(block.capacity) / 16 % 2 == 1 ? odd_chunk_blocks
                                                                     : even_chunk_blocks);
            std::vector<query::CellCandidate> fast, portable;
            filter.Candidates(s.refs()[b], block.size, fast);
            filter.Candidates(s.refs()[b], block.size, portable, /*portable=*/true);
            ASSERT_EQ(fast.size(), portable.size());
            for (std::size_t c = 0; c < fast.size(); ++c) {
              EXPECT_EQ(fast[c].slot, portable[c].slot);
              EXPECT_EQ(fast[c].bound, portable[c].bound);
            }
            for (std::uint32_t j = 0; j < block.size; ++j) {
              const double product =
                  std::max(query::StateSimilarity(s, *prepared, block, j), 0.0) *
                  std::max(query::TaskSimilarity(s, *prepared, block.slots[j]), 0.0);
              ++checked;
              auto found = std::find_if(fast.begin(), fast.end(),
                                        [&](const auto& c) { return c.slot == j; });
              if (product >= cut) {
                ++reaching;
                ASSERT_NE(found, fast.end()) << "block " << b << " slot " << j << " product "
                                             << product << " cut " << cut;
                EXPECT_GE(found->bound, product);
              }
            }
            passed += fast.size();
            slots += block.size;
          }
        }
      }
    }
  }
  EXPECT_GT(reaching, 100u);
  EXPECT_GT(odd_chunk_blocks, 0u);
  EXPECT_GT(even_chunk_blocks, 0u);
  // The filter must filter: far fewer slots pass than there are.
  EXPECT_LT(passed, slots / 2) << "checked " << checked;
}

}  // namespace
}  // namespace bblib::testing
