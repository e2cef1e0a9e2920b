# libFuzzer targets for request parsing and validation (issue 4). Built when BBLIB_FUZZ is ON,
# which needs clang (-fsanitize=fuzzer). scripts/fuzz configures build-fuzz with clang, ASan and
# UBSan everywhere (BBLIB_SANITIZE) and -fsanitize=fuzzer-no-link so the libraries under test
# report coverage, then fuzzes each target for a bounded time. The CTest `fuzz_<name>_corpus`
# (label slow) replays the seed corpus and the regression inputs of each target.
option(BBLIB_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BBLIB_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
endif()
if(NOT TARGET bblib_protocol)
  message(STATUS "fuzz targets not built: bblib_protocol is missing")
  return()
endif()

set(BBLIB_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
set(BBLIB_FUZZ_TARGETS "")

# bblib_add_fuzzer(NAME name SOURCES ... LIBS ...): one libFuzzer executable and its replay test.
function(bblib_add_fuzzer)
  cmake_parse_arguments(F "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${F_NAME} ${F_SOURCES})
  target_include_directories(${F_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS} bblib_warnings)
  target_compile_options(${F_NAME} PRIVATE ${BBLIB_FUZZ_FLAGS})
  target_link_options(${F_NAME} PRIVATE ${BBLIB_FUZZ_FLAGS})
  add_test(NAME ${F_NAME}_corpus
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh $<TARGET_FILE:${F_NAME}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_NAME}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${F_NAME})
  set_tests_properties(${F_NAME}_corpus PROPERTIES LABELS slow TIMEOUT 600)
  set(BBLIB_FUZZ_TARGETS ${BBLIB_FUZZ_TARGETS} ${F_NAME} PARENT_SCOPE)
endfunction()

bblib_add_fuzzer(NAME fuzz_experiences_json SOURCES fuzz_experiences_json.cc LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_behavior_json SOURCES fuzz_behavior_json.cc LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_configuration_json SOURCES fuzz_configuration_json.cc
                 LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_schema_json SOURCES fuzz_schema_json.cc LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_query_json SOURCES fuzz_query_json.cc LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_library_document SOURCES fuzz_library_document.cc LIBS bblib_protocol)
bblib_add_fuzzer(NAME fuzz_bagel_yaml SOURCES fuzz_bagel_yaml.cc LIBS bblib_protocol)
# The router and the header checks depend on core only: compiled in, without the server's
# storage and HTTP dependencies.
bblib_add_fuzzer(NAME fuzz_http_guard
                 SOURCES fuzz_http_guard.cc ${PROJECT_SOURCE_DIR}/server/http_router.cc
                         ${PROJECT_SOURCE_DIR}/server/http_guard.cc
                 LIBS bblib_core)

# The plain-request scanner against cpp-httplib's own parser (the compiled library from Debian).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
bblib_add_fuzzer(NAME fuzz_plain_request
                 SOURCES fuzz_plain_request.cc ${PROJECT_SOURCE_DIR}/server/plain_request.cc
                         ${PROJECT_SOURCE_DIR}/server/header_check.cc
                         ${PROJECT_SOURCE_DIR}/tests/server/httplib_reference.cc
                 LIBS bblib_core PkgConfig::FUZZ_HTTPLIB)

add_custom_target(fuzz_targets DEPENDS ${BBLIB_FUZZ_TARGETS})
