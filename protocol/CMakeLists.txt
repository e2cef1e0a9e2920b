# The wire formats (JSON and YAML): the only user of nlohmann-json and yaml-cpp in the libraries.
file(GLOB BBLIB_PROTOCOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(NOT BBLIB_PROTOCOL_SOURCES)
  return()
endif()
add_library(bblib_protocol ${BBLIB_PROTOCOL_SOURCES})
target_include_directories(bblib_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bblib_protocol PUBLIC bblib_core bblib_graph PRIVATE nlohmann_json::nlohmann_json
                      PkgConfig::YAMLCPP bblib_warnings)
