troupe_add_gtest(troupe_dbn_tests
  SOURCES navigator_test.cpp causal_attention_test.cpp temporal_lstm_test.cpp losses_test.cpp generate_test.cpp floor_limits_test.cpp padding_test.cpp
  LIBS troupe_dbn)
troupe_use_torch(troupe_dbn_tests)
