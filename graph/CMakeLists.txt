# Executing Bagel graphs: the evaluator, interval analysis and parameter binding (std only).
add_library(bblib_graph
  evaluator.cc
  graph_check_text.cc
  graph_plan.cc
  interval.cc
  interval_analysis.cc
  merge.cc
  node_functions.cc
  node_intervals.cc
  parameter_binding.cc
)
target_include_directories(bblib_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_graph PUBLIC bblib_core PRIVATE bblib_warnings)
