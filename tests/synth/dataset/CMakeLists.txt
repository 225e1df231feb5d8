troupe_add_gtest(troupe_synth_dataset_tests
  SOURCES dataset_test.cpp
  LIBS troupe_synth troupe_dataset)
troupe_use_torch(troupe_synth_dataset_tests)
