# bblib_storage: the SQLite store. The migrations in migrations/NNNN_*.sql are embedded at build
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
  contribution_writer.cc
  file_check.cc
  migrator.cc
  open_store.cc
  sqlite_connection.cc
  sqlite_store.cc
  sqlite_store_content.cc
  sqlite_store_read.cc
  sqlite_store_write.cc
  transaction.cc
  uuid.cc
  writer_lock.cc
  ${BBLIB_EMBEDDED_MIGRATIONS}
)
target_include_directories(bblib_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_storage PUBLIC bblib_core PkgConfig::SQLITE3 Threads::Threads
                      PRIVATE bblib_warnings)
