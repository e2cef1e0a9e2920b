# bblib_evolution: controllers evolved in simulation (Auerbach & Bongard 2009): the segmented
# robot in ODE, the CTRNN as a Bagel graph run on bblib_graph, the incremental-shaping hill
# climber, and `bblib-sim evolve` (docs/evolution.md). A client of the server, never storage.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_library(bblib_evolution
  ctrnn.cc
  episode.cc
  ode_scope.cc
  segmented_robot.cc
  shaping.cc
  task.cc
)
target_include_directories(bblib_evolution PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_evolution PUBLIC bblib_core bblib_graph PkgConfig::ODE
                      PRIVATE Threads::Threads bblib_warnings)

# `evolve` stores each controller through the C++ client when it is built.
if(TARGET bblib_client)
  target_sources(bblib_evolution PRIVATE evolve_mode.cc library_writer.cc)
  target_link_libraries(bblib_evolution PRIVATE bblib_client)
  target_compile_definitions(bblib_evolution PUBLIC BBLIB_EVOLUTION_HAS_HTTP=1)
else()
  target_sources(bblib_evolution PRIVATE evolve_mode.cc)
endif()

# The subcommand for bblib-sim (CLI11 is header-only and slow to compile: one file).
if(TARGET CLI11::CLI11)
  target_sources(bblib_evolution PRIVATE evolve_command.cc)
  target_link_libraries(bblib_evolution PRIVATE CLI11::CLI11)
endif()
