add_library(bblib_testing temp_dir.cc)
target_include_directories(bblib_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_testing PUBLIC bblib_core PRIVATE bblib_warnings)
# OpenReadOnly, for the tests that check a library file after its server stopped.
if(TARGET bblib_storage)
  add_library(bblib_testing_store read_only_store.cc)
  target_include_directories(bblib_testing_store PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(bblib_testing_store PUBLIC bblib_storage PRIVATE bblib_warnings)
endif()
# ServeProcess: `bblib serve` of this build as a child process, for the tests of the real server.
add_library(bblib_testing_serve serve_process.cc)
target_include_directories(bblib_testing_serve PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(bblib_testing_serve PRIVATE
                           BBLIB_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_link_libraries(bblib_testing_serve PRIVATE bblib_warnings)
