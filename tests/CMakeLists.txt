include(GoogleTest)

# bblib_add_test(NAME name SOURCES ... LIBS ... [LABELS ...]): one GoogleTest executable.
function(bblib_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} bblib_testing GTest::gtest GTest::gtest_main
                        bblib_warnings)
  target_compile_definitions(${T_NAME} PRIVATE
    BBLIB_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    BBLIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BBLIB_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set(labels ${T_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

add_subdirectory(testing)

foreach(component core storage protocol query graph report server clients cli python bench sim_runner evolution)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

if(BBLIB_FUZZ)  # -DBBLIB_FUZZ=ON (clang): the libFuzzer targets of tests/fuzz
  add_subdirectory(fuzz)
endif()

# The layering of docs/architecture.md, checked on every #include line.
add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS unit)
