find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND TARGET bblib)
  add_test(NAME python_client
           COMMAND ${Python3_EXECUTABLE} -m unittest -v test_client
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_client PROPERTIES
    ENVIRONMENT "BBLIB_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONDONTWRITEBYTECODE=1"
    LABELS "unit" TIMEOUT 120)
endif()
