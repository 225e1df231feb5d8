troupe_add_gtest(troupe_generate_tests
  SOURCES generate_test.cpp edit_record_test.cpp model_dir_test.cpp
  LIBS troupe_generate troupe_synth_music)
troupe_use_torch(troupe_generate_tests)
