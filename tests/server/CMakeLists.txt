if(TARGET bblib_service)
  # The writer thread alone (no HTTP) on a real library file.
  bblib_add_test(NAME write_queue_test
    SOURCES write_queue_test.cc write_queue_async_test.cc write_queue_collect_test.cc
    write_queue_hook_test.cc
    forwarding_store.cc
    ${PROJECT_SOURCE_DIR}/tests/storage/store_fixtures.cc
    LIBS bblib_service)
endif()
if(TARGET bblib_http)
  pkg_check_modules(HTTPLIB_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
  bblib_add_test(NAME server_test
    SOURCES http_test.cc http_guard_test.cc http_router_test.cc openapi_test.cc concurrency_test.cc keep_alive_test.cc
    slow_client_test.cc health_test.cc metrics_test.cc pool_pressure_test.cc answer_text_test.cc
    deferred_answer_test.cc plain_request_test.cc httplib_reference.cc header_check_test.cc
    server_fixture.cc
    LIBS bblib_http bblib_service bblib_testing_store PkgConfig::HTTPLIB_TEST PkgConfig::YAMLCPP
    nlohmann_json::nlohmann_json)
  # HttpServer::Stop under a saturated pool (about 4 s), and the connection loop (about 5 s).
  bblib_add_test(NAME server_stop_test
    SOURCES stop_test.cc connection_test.cc server_fixture.cc
    LIBS bblib_http bblib_service bblib_testing_store PkgConfig::HTTPLIB_TEST
    nlohmann_json::nlohmann_json)
  bblib_add_test(NAME maturity_http_test
    SOURCES maturity_routes_test.cc maturity_fixture.cc server_fixture.cc
    LIBS bblib_http bblib_service PkgConfig::HTTPLIB_TEST nlohmann_json::nlohmann_json)
  # Headless chromium (skips without it); about 15 s.
  bblib_add_test(NAME dashboard_test
    SOURCES dashboard_test.cc chromium.cc maturity_fixture.cc server_fixture.cc
    LIBS bblib_http bblib_service PkgConfig::HTTPLIB_TEST nlohmann_json::nlohmann_json
    LABELS slow)
endif()
