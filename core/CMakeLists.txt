add_library(bblib_core
  behavior.cc
  canonical.cc
  configuration.cc
  context.cc
  experience.cc
  growth.cc
  graph.cc
  library.cc
  maturity.cc
  maturity_summary.cc
  query_request.cc
  schema.cc
  sha256.cc
  stats.cc
  status.cc
  units.cc
)
target_include_directories(bblib_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_core PRIVATE bblib_warnings)
