troupe_add_gtest(troupe_core_tests SOURCES npy_test.cpp atomic_file_test.cpp input_test.cpp LIBS troupe_core)
