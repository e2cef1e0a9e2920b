add_library(bblib_testing temp_dir.cc)
target_include_directories(bblib_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_testing PUBLIC bblib_core PRIVATE bblib_warnings)
