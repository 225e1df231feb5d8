troupe_add_gtest(troupe_synth_music_tests
  SOURCES music_test.cpp wav_write_test.cpp
  LIBS troupe_synth_music)
