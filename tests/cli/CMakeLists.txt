if(TARGET bblib)
  # Commands on library files (cli_test.cc) and `bblib serve` as a process (serve_process_test.cc).
  bblib_add_test(NAME cli_test SOURCES cli_test.cc serve_process_test.cc cli_fixture.cc
    LIBS bblib_storage bblib_testing_serve)
  add_dependencies(cli_test bblib)
  if(TARGET bblib_http)
    pkg_check_modules(HTTPLIB_DURABILITY REQUIRED IMPORTED_TARGET cpp-httplib)
    bblib_add_test(NAME durability_test
      SOURCES durability_test.cc ${PROJECT_SOURCE_DIR}/tests/server/server_fixture.cc
      LIBS bblib_storage bblib_http bblib_testing_store bblib_testing_serve
      PkgConfig::HTTPLIB_DURABILITY
      PkgConfig::SQLITE3
      LABELS slow)
    add_dependencies(durability_test bblib)
  endif()
endif()
