# libzip writes the hostile archives of npz_test.cpp (tests/common/zip_members.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
troupe_add_gtest(troupe_io_tests
  SOURCES pickle_read_test.cpp pickle_write_test.cpp npz_test.cpp npy_codec_test.cpp
  LIBS troupe_data PkgConfig::LIBZIP)
