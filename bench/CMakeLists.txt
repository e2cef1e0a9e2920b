# Benchmarks (Google Benchmark). Each prints ratios against a baseline measured in the same run.
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: benchmarks are not built")
  return()
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/storage_bench.cc AND TARGET bblib_storage)
  add_executable(storage_bench storage_bench.cc)
  target_link_libraries(storage_bench PRIVATE bblib_storage PkgConfig::SQLITE3
                        benchmark::benchmark bblib_warnings)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/query_bench.cc AND TARGET bblib_query)
  add_executable(query_bench query_bench.cc)
  target_link_libraries(query_bench PRIVATE bblib_query benchmark::benchmark bblib_warnings)
endif()
