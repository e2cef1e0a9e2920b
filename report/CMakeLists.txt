# Plots of a library's maturity as standalone SVG documents (standard library only).
add_library(bblib_report plots.cc stats_text.cc svg.cc)
target_include_directories(bblib_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_report PUBLIC bblib_core PRIVATE bblib_warnings)
