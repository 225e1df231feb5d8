troupe_add_gtest(troupe_train_tests SOURCES adan_test.cpp ema_test.cpp LIBS troupe_train)
troupe_use_torch(troupe_train_tests)
