if(NOT TARGET bblib_sim)
  return()
endif()
# Fast tests without physics runs (unit).
set(sim_test_sources gait_test.cc features_test.cc follower_test.cc course_test.cc cmaes_test.cc)
set(sim_test_libs bblib_sim)
# The experience contract test reads the runner's bodies with the protocol's decoder.
if(TARGET bblib_protocol)
  list(APPEND sim_test_sources experience_test.cc)
  list(APPEND sim_test_libs bblib_protocol)
endif()
bblib_add_test(NAME sim_test SOURCES ${sim_test_sources} LIBS ${sim_test_libs})

# Physics runs in the real ODE world (walking, the 12 cm step, failures): over 10 s in all.
bblib_add_test(NAME sim_physics_test SOURCES physics_test.cc failure_test.cc LIBS bblib_sim
               LABELS slow)

# Against a real server (the `bblib` binary of this build; skipped without it): operator runs,
# a server restart, autonomous traversal, optimization.
if(TARGET bblib_client)
  bblib_add_test(NAME sim_server_test
                 SOURCES http_sink_test.cc restart_test.cc auto_test.cc optimize_test.cc
                 LIBS bblib_sim bblib_client bblib_testing_serve nlohmann_json::nlohmann_json
                 LABELS slow)
endif()

# The study's quick mode (scripts/study --quick): every stage end to end against real servers.
if(TARGET bblib AND TARGET bblib-sim)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME study_quick
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/study --quick
                     --bin-dir ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                     --out ${CMAKE_CURRENT_BINARY_DIR}/study/results.md
                     --work ${CMAKE_CURRENT_BINARY_DIR}/study/work)
    set_tests_properties(study_quick PROPERTIES LABELS slow TIMEOUT 1200)
  endif()
endif()
