bblib_add_test(NAME storage_test
  SOURCES store_fixtures.cc open_test.cc record_test.cc apply_test.cc forget_test.cc
          batch_backup_test.cc content_test.cc
  LIBS bblib_storage)
