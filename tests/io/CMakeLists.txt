troupe_add_gtest(troupe_io_tests
  SOURCES pickle_read_test.cpp pickle_write_test.cpp npz_test.cpp npy_codec_test.cpp
  LIBS troupe_data)
