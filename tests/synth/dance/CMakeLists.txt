troupe_add_gtest(troupe_synth_dance_tests
  SOURCES choreography_test.cpp joint_limits_test.cpp
  LIBS troupe_synth_dance)
