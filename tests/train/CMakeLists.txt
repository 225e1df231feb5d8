troupe_add_gtest(troupe_train_tests SOURCES adan_test.cpp ema_test.cpp checkpoint_test.cpp trainers_test.cpp
  LIBS troupe_train troupe_trainers PkgConfig::SNDFILE)
troupe_use_torch(troupe_train_tests)
