troupe_add_gtest(troupe_train_tests SOURCES adan_test.cpp ema_test.cpp trainers_test.cpp
  LIBS troupe_train troupe_trainers PkgConfig::SNDFILE)
troupe_use_torch(troupe_train_tests)

# `troupe train --nproc 2` end to end (loopback Gloo).
troupe_add_gtest(troupe_data_parallel_tests SOURCES data_parallel_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(troupe_data_parallel_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_data_parallel_tests troupe)
