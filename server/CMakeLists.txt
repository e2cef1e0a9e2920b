# The server: use cases (service, writer, snapshots) and the HTTP adapter on cpp-httplib.
foreach(dependency bblib_storage bblib_protocol bblib_query)
  if(NOT TARGET ${dependency})
    message(STATUS "bblib server not built yet: ${dependency} is missing")
    return()
  endif()
endforeach()
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(bblib_service
  metrics.cc
  read_pool.cc
  service.cc
  snapshot_registry.cc
  write_queue.cc
)
target_include_directories(bblib_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_service PUBLIC bblib_storage bblib_query Threads::Threads
                      PRIVATE bblib_warnings)

# No Eigen in these files: httplib.h's <resolv.h> breaks Eigen's headers.
add_library(bblib_http
  http_guard.cc
  http_router.cc
  http_routes.cc
  http_server.cc
  serve.cc
)
target_include_directories(bblib_http PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_http PUBLIC bblib_service bblib_protocol PRIVATE PkgConfig::HTTPLIB
                      bblib_warnings)
