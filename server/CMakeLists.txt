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
  store_follower.cc
  write_queue.cc
)
target_include_directories(bblib_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_service PUBLIC bblib_storage bblib_query Threads::Threads
                      PRIVATE bblib_warnings)

# The dashboard's page, script and style sheet, embedded as byte arrays (dashboard/embed.cmake).
set(dashboard_assets index.html dashboard.js dashboard.css)
set(dashboard_header ${CMAKE_CURRENT_BINARY_DIR}/generated/server/dashboard_assets.h)
list(TRANSFORM dashboard_assets PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/
     OUTPUT_VARIABLE dashboard_files)
string(REPLACE ";" "," dashboard_list "${dashboard_assets}")
add_custom_command(OUTPUT ${dashboard_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${dashboard_header} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/dashboard
          -DASSETS=${dashboard_list} -P ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed.cmake
  DEPENDS ${dashboard_files} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed.cmake
  COMMENT "Embedding the dashboard" VERBATIM)

# No Eigen in these files: httplib.h's <resolv.h> breaks Eigen's headers.
add_library(bblib_http
  ${dashboard_header}
  connection_watch.cc
  dashboard_routes.cc
  http_answers.cc
  http_guard.cc
  http_router.cc
  http_routes.cc
  http_server.cc
  http_server_requests.cc
  header_check.cc
  http_connection.cc
  plain_request.cc
  serve.cc
)
target_include_directories(bblib_http PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bblib_http PUBLIC bblib_service bblib_protocol PRIVATE PkgConfig::HTTPLIB
                      bblib_report bblib_warnings)
