# The C++ client against an in-process server (tests/server/server_fixture.cc).
if(TARGET bblib_client AND TARGET bblib_http)
  pkg_check_modules(HTTPLIB_CLIENT_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
  bblib_add_test(NAME client_test
    SOURCES client_test.cc client_errors_test.cc client_retry_test.cc
            ${PROJECT_SOURCE_DIR}/tests/server/server_fixture.cc
    LIBS bblib_client bblib_http bblib_service bblib_protocol PkgConfig::HTTPLIB_CLIENT_TEST)
endif()
