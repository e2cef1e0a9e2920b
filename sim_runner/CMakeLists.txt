# sim_runner: the ODE hexapod runner `bblib-sim` (SPEC section 8), a client of the server: it
# links core (domain types, canonical JSON text) and never storage.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "sim_runner needs Eigen3")
endif()

add_library(bblib_sim
  course.cc
  gait_generator.cc
  gait_params.cc
  hexapod.cc
  leg_kinematics.cc
  bench.cc
  cmaes.cc
  configuration_file.cc
  cycle_meter.cc
  experience_json.cc
  experience_sink.cc
  grid_map.cc
  ode_handles.cc
  operator_profile.cc
  pattern_optimizer.cc
  physics_world.cc
  query_weights.cc
  mode_support.cc
  auto_mode.cc
  optimize_mode.cc
  robot_controller.cc
  run_modes.cc
  simulation.cc
  stability.cc
  svg_plot.cc
  terrain_features.cc
  trajectory_follower.cc
  terrain.cc
)
target_include_directories(bblib_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_sim PUBLIC bblib_core PkgConfig::ODE Eigen3::Eigen
                      PRIVATE PkgConfig::YAMLCPP Threads::Threads bblib_warnings)
target_compile_definitions(bblib_sim PUBLIC BBLIB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# The HTTP sink needs the C++ client library; without it `--server` is refused by name.
if(TARGET bblib_client)
  target_sources(bblib_sim PRIVATE http_sink.cc server_chooser.cc)
  target_link_libraries(bblib_sim PRIVATE bblib_client)
  target_compile_definitions(bblib_sim PUBLIC BBLIB_SIM_HAS_HTTP=1)
endif()

add_executable(bblib-sim main.cc)
target_link_libraries(bblib-sim PRIVATE bblib_sim bblib_warnings)
target_link_libraries(bblib-sim PRIVATE bblib_evolution)  # `evolve` (evolution/)
if(TARGET CLI11::CLI11)
  target_link_libraries(bblib-sim PRIVATE CLI11::CLI11)
endif()
