if(NOT TARGET bblib_sim)
  return()
endif()
bblib_add_test(NAME sim_test
  SOURCES gait_test.cc
  LIBS bblib_sim)
