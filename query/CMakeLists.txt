# The query engine (docs/query.md): snapshot, scan, exact phase, answer. No SQLite, no HTTP.
add_library(bblib_query
  answer_builder.cc
  answer_table.cc
  block.cc
  block_scans.cc
  cell_codes.cc
  exact.cc
  exact_candidates.cc
  parameters.cc
  prepared_query.cc
  retrieve.cc
  retrieve_candidates.cc
  retrieve_pruned.cc
  retrieve_scan.cc
  scan.cc
  snapshot.cc
  snapshot_holder.cc
  snapshot_updater.cc
)
target_include_directories(bblib_query PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_query PUBLIC bblib_core Threads::Threads PRIVATE bblib_warnings)
# The scan kernels are the hot loop: -O3 lets GCC vectorize them with its dynamic cost model.
set_source_files_properties(scan.cc PROPERTIES COMPILE_OPTIONS "-O3")
