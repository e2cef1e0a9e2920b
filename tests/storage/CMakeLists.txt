# The storage suite: most tests run once per backend (SQLite, and PostgreSQL when a server is
# configured, see store_fixtures.h); pg_test.cc holds the PostgreSQL-only tests.
set(storage_test_sources store_fixtures.cc open_test.cc record_test.cc apply_test.cc
    forget_test.cc batch_backup_test.cc content_test.cc)
if(BBLIB_POSTGRES)
  list(APPEND storage_test_sources pg_test.cc)
endif()
bblib_add_test(NAME storage_test SOURCES ${storage_test_sources} LIBS bblib_storage)

# The bblib binary on a PostgreSQL library (merge into it, export from it).
if(BBLIB_POSTGRES AND TARGET bblib)
  bblib_add_test(NAME storage_pg_cli_test SOURCES store_fixtures.cc pg_cli_test.cc
                 LIBS bblib_storage)
  add_dependencies(storage_pg_cli_test bblib)
endif()
