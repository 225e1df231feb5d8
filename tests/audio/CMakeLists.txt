troupe_add_gtest(troupe_audio_tests
  SOURCES analytic_test.cpp chroma_test.cpp decode_test.cpp features_test.cpp frontend_test.cpp
          hpss_test.cpp resample_test.cpp rhythm_test.cpp golden.cpp
  LIBS troupe_audio PkgConfig::SNDFILE nlohmann_json::nlohmann_json)
