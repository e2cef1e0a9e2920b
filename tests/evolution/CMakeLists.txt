# Evolution (evolution/): the CTRNN graph against eq. 1, the robot's sensors on staged scenes in
# real ODE, and the hill climber's repeatability and acceptance rule.
if(TARGET bblib_evolution)
  bblib_add_test(NAME evolution_test
    SOURCES ctrnn_test.cc robot_test.cc shaping_test.cc
    LIBS bblib_evolution bblib_graph)
endif()

# Storing a run through the C++ client against an in-process server.
if(TARGET bblib_evolution AND TARGET bblib_client AND TARGET bblib_http)
  pkg_check_modules(HTTPLIB_EVOLUTION_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
  bblib_add_test(NAME evolution_server_test
    SOURCES library_writer_test.cc ${PROJECT_SOURCE_DIR}/tests/server/server_fixture.cc
    LIBS bblib_evolution bblib_client bblib_http bblib_service bblib_protocol
         PkgConfig::HTTPLIB_EVOLUTION_TEST)
endif()
