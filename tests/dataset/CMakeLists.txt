troupe_add_gtest(troupe_dataset_tests
  SOURCES aioz_test.cpp prepare_test.cpp
  LIBS troupe_dataset PkgConfig::SNDFILE)
troupe_use_torch(troupe_dataset_tests)
