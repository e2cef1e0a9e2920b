# The storage suite: most tests run once per backend (SQLite, and PostgreSQL when a server is
# configured, see store_fixtures.h); pg_test.cc holds the PostgreSQL-only tests.
set(storage_test_sources store_fixtures.cc open_test.cc record_test.cc apply_test.cc
    forget_test.cc batch_backup_test.cc content_test.cc migration_test.cc
    value_blob_test.cc)
if(BBLIB_POSTGRES)
  list(APPEND storage_test_sources pg_test.cc)
endif()
bblib_add_test(NAME storage_test SOURCES ${storage_test_sources} LIBS bblib_storage)
# The SQLite writer's batch shortcuts and WAL bound (sqlite_store.cc, contribution ids,
# wal_autocheckpoint), and its WAL write buffer (with failing writes and crashes).
bblib_add_test(NAME storage_writer_test
               SOURCES store_fixtures.cc wal_bound_test.cc batch_ids_test.cc
                       batch_evaluations_test.cc
                       wal_write_buffer_test.cc wal_write_buffer_fault_test.cc
               LIBS bblib_storage)

# The PostgreSQL server restarted under a writing store; alone, since it cuts every connection.
if(BBLIB_POSTGRES)
  add_executable(storage_pg_fault_test store_fixtures.cc pg_fault_test.cc)
  target_link_libraries(storage_pg_fault_test PRIVATE bblib_storage bblib_testing GTest::gtest
                        GTest::gtest_main bblib_warnings)
  gtest_discover_tests(storage_pg_fault_test DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS slow RUN_SERIAL TRUE)
endif()

# The bblib binary on a PostgreSQL library (merge into it, export from it).
if(BBLIB_POSTGRES AND TARGET bblib)
  bblib_add_test(NAME storage_pg_cli_test SOURCES store_fixtures.cc pg_cli_test.cc
                 LIBS bblib_storage)
  add_dependencies(storage_pg_cli_test bblib)
endif()

# Faults over HTTP (engineer H2): `bblib serve` on PostgreSQL while the cluster restarts
# (slow, RUN_SERIAL: it cuts every connection), with broken pool connections and a busy
# database (pool), and an unreachable database at start (needs no server).
if(BBLIB_POSTGRES AND TARGET bblib AND TARGET bblib_http)
  pkg_check_modules(HTTPLIB_PG_FAULT_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
  foreach(pg_http_test pg_http_fault_test pg_http_pool_test pg_unreachable_test)
    add_executable(storage_${pg_http_test} store_fixtures.cc pg_serve_process.cc
                   ${pg_http_test}.cc)
    target_link_libraries(storage_${pg_http_test} PRIVATE bblib_storage bblib_protocol
                          bblib_testing bblib_testing_serve PkgConfig::HTTPLIB_PG_FAULT_TEST
                          nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main
                          bblib_warnings)
    target_compile_definitions(storage_${pg_http_test} PRIVATE
                               BBLIB_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    add_dependencies(storage_${pg_http_test} bblib)
  endforeach()
  gtest_discover_tests(storage_pg_http_fault_test DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS slow RUN_SERIAL TRUE)
  gtest_discover_tests(storage_pg_http_pool_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  gtest_discover_tests(storage_pg_unreachable_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endif()

# Change tracking of a shared PostgreSQL library (what a server's follower relies on).
if(BBLIB_POSTGRES)
  bblib_add_test(NAME storage_pg_change_test SOURCES store_fixtures.cc pg_change_test.cc
                 LIBS bblib_storage)
endif()

# Three `bblib serve` on one PostgreSQL library, clients posting overlapping experiences to all.
if(BBLIB_POSTGRES AND TARGET bblib AND TARGET bblib_protocol)
  pkg_check_modules(HTTPLIB_PG_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
  bblib_add_test(NAME storage_pg_multi_server_test SOURCES store_fixtures.cc
                 pg_multi_server_test.cc
                 LIBS bblib_storage bblib_protocol bblib_testing_serve PkgConfig::HTTPLIB_PG_TEST
                 nlohmann_json::nlohmann_json LABELS slow)
  add_dependencies(storage_pg_multi_server_test bblib)
endif()
