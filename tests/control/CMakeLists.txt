troupe_add_gtest(troupe_control_tests
  SOURCES formation_test.cpp path_planner_test.cpp plan_test.cpp
  LIBS troupe_control)
target_compile_definitions(troupe_control_tests PRIVATE TROUPE_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
