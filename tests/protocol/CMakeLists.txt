file(GLOB BBLIB_PROTOCOL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(BBLIB_PROTOCOL_TESTS AND TARGET bblib_protocol)
  bblib_add_test(NAME protocol_test SOURCES ${BBLIB_PROTOCOL_TESTS}
    LIBS bblib_protocol nlohmann_json::nlohmann_json PkgConfig::YAMLCPP)
endif()
