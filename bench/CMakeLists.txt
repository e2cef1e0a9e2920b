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

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/http_bench.cc AND TARGET bblib_http)
  pkg_check_modules(HTTPLIB_BENCH REQUIRED IMPORTED_TARGET cpp-httplib)
  add_executable(http_bench http_bench.cc http_bench_library.cc http_load.cc)
  target_include_directories(http_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(http_bench PRIVATE bblib_http bblib_service PkgConfig::HTTPLIB_BENCH
                        bblib_warnings)
endif()

# One, two and three servers on one PostgreSQL library against one on SQLite (issue 9).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/multi_server_bench.cc AND TARGET bblib_http
   AND BBLIB_POSTGRES)
  pkg_check_modules(HTTPLIB_MULTI_BENCH REQUIRED IMPORTED_TARGET cpp-httplib)
  add_executable(multi_server_bench multi_server_bench.cc http_bench_library.cc http_load.cc)
  target_include_directories(multi_server_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(multi_server_bench PRIVATE bblib_http bblib_service bblib_storage
                        PkgConfig::HTTPLIB_MULTI_BENCH bblib_warnings)
endif()
