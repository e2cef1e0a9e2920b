# The C++ client library of the HTTP API (SPEC section 5): typed calls, errors as values.
if(NOT TARGET bblib_protocol)
  message(STATUS "bblib C++ client not built yet: bblib_protocol is missing")
  return()
endif()
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(bblib_client
  client.cc
  http_transport.cc
  server_url.cc
)
target_include_directories(bblib_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_client PUBLIC bblib_core
                      PRIVATE bblib_protocol PkgConfig::HTTPLIB bblib_warnings)
