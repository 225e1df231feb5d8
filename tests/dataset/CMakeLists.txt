troupe_add_gtest(troupe_dataset_tests
  SOURCES aioz_test.cpp prepare_test.cpp
  LIBS troupe_dataset PkgConfig::SNDFILE)
troupe_use_torch(troupe_dataset_tests)
target_compile_definitions(troupe_dataset_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_dataset_tests troupe)  # `troupe data info` as a user runs it
