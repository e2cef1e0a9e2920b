if(TARGET bblib)
  bblib_add_test(NAME cli_test SOURCES cli_test.cc LIBS bblib_storage)
  add_dependencies(cli_test bblib)
endif()
