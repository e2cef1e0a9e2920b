# The `bblib` command-line tool. CLI11 is included by main.cc only (it costs ~7 s per file).
foreach(dependency bblib_storage bblib_protocol bblib_query bblib_graph bblib_http bblib_client)
  if(NOT TARGET ${dependency})
    message(STATUS "bblib CLI not built yet: ${dependency} is missing")
    return()
  endif()
endforeach()

add_executable(bblib
  main.cc
  cli_common.cc
  cmd_graph.cc
  cmd_io.cc
  cmd_library.cc
  cmd_merge.cc
  cmd_plot.cc
  cmd_query.cc
  cmd_remote.cc
  cmd_stats.cc
)
target_include_directories(bblib PRIVATE ${PROJECT_SOURCE_DIR})
if(TARGET CLI11::CLI11)
  target_link_libraries(bblib PRIVATE CLI11::CLI11)
endif()
target_link_libraries(bblib PRIVATE bblib_storage bblib_protocol bblib_query bblib_graph
                      bblib_http bblib_report bblib_client bblib_warnings)
