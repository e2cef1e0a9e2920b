# bblib_storage: the SQLite store, and the PostgreSQL store (storage/postgres/, libpqxx) when
# BBLIB_POSTGRES is on (the default when libpqxx is found). The migrations in migrations/NNNN_*.sql are embedded at build
# time into a generated .cc, so editing an SQL file rebuilds the library.
file(GLOB BBLIB_MIGRATION_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/migrations/[0-9][0-9][0-9][0-9]_*.sql)
list(SORT BBLIB_MIGRATION_FILES)
set(BBLIB_EMBEDDED_MIGRATIONS ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
add_custom_command(
  OUTPUT ${BBLIB_EMBEDDED_MIGRATIONS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${BBLIB_EMBEDDED_MIGRATIONS}
          "-DFILES=${BBLIB_MIGRATION_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${BBLIB_MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding SQL migrations"
  VERBATIM)

add_library(bblib_storage
  behavior_codec.cc
  casebase_table.cc
  content_table.cc
  evaluation_table.cc
  experience_values.cc
  contribution_writer.cc
  file_check.cc
  migrator.cc
  open_store.cc
  pending_evaluations.cc
  sqlite_connection.cc
  sqlite_store.cc
  sqlite_store_content.cc
  sqlite_store_read.cc
  sqlite_store_write.cc
  transaction.cc
  uuid.cc
  value_migrations.cc
  wal_checkpointer.cc
  wal_write_buffer.cc
  writer_lock.cc
  ${BBLIB_EMBEDDED_MIGRATIONS}
)
target_include_directories(bblib_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_storage PUBLIC bblib_core PkgConfig::SQLITE3 Threads::Threads
                      PRIVATE bblib_warnings)

# The PostgreSQL store: migrations/postgres/NNNN_*.sql are embedded the same way.
pkg_check_modules(PQXX QUIET IMPORTED_TARGET libpqxx)
if(PQXX_FOUND)
  set(bblib_postgres_default ON)
else()
  set(bblib_postgres_default OFF)
endif()
option(BBLIB_POSTGRES "Build the PostgreSQL store (libpqxx)" ${bblib_postgres_default})
if(BBLIB_POSTGRES)
  if(NOT PQXX_FOUND)
    message(FATAL_ERROR
            "BBLIB_POSTGRES is ON but libpqxx was not found (apt-get install libpqxx-dev)")
  endif()
  file(GLOB BBLIB_PG_MIGRATION_FILES CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/migrations/postgres/[0-9][0-9][0-9][0-9]_*.sql)
  list(SORT BBLIB_PG_MIGRATION_FILES)
  set(BBLIB_EMBEDDED_PG_MIGRATIONS ${CMAKE_CURRENT_BINARY_DIR}/embedded_pg_migrations.cc)
  add_custom_command(
    OUTPUT ${BBLIB_EMBEDDED_PG_MIGRATIONS}
    COMMAND ${CMAKE_COMMAND} -DOUT=${BBLIB_EMBEDDED_PG_MIGRATIONS}
            "-DFILES=${BBLIB_PG_MIGRATION_FILES}" -DFUNCTION=EmbeddedPgMigrations
            -DHEADER=storage/postgres/pg_migrator.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    DEPENDS ${BBLIB_PG_MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    COMMENT "Embedding PostgreSQL migrations"
    VERBATIM)
  target_sources(bblib_storage PRIVATE
    postgres/pg_casebase.cc
    postgres/pg_content.cc
    postgres/pg_contribution_preload.cc
    postgres/pg_contribution_writer.cc
    postgres/pg_evaluations.cc
    postgres/pg_failure.cc
    postgres/pg_migrator.cc
    postgres/pg_store.cc
    postgres/pg_store_read.cc
    postgres/pg_store_write.cc
    postgres/pg_values.cc
    ${BBLIB_EMBEDDED_PG_MIGRATIONS})
  target_link_libraries(bblib_storage PUBLIC PkgConfig::PQXX)
  target_compile_definitions(bblib_storage PUBLIC BBLIB_HAVE_POSTGRES=1)
endif()
