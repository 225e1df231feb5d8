// The general .npy encoder and decoder that the pickle and npz code build on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/npy.h"

namespace troupe {
namespace {

struct DtypeCase {
  const char* dtype;
  std::vector<double> extremes;  // the smallest and largest values it holds, and one in between
};

const DtypeCase kCases[] = {
    {"<f4", {-3.4028234663852886e38, 0.15625, 3.4028234663852886e38}},
    {"<f8", {-1.7976931348623157e308, 0.1, 1.7976931348623157e308}},
    {"|i1", {-128, 5, 127}},
    {"<i2", {-32768, -5, 32767}},
    {"<i4", {-2147483648.0, 7, 2147483647.0}},
    {"<i8", {-9223372036854775808.0, -3, 9223372036854774784.0}},
    {"|u1", {0, 200, 255}},
    {"<u2", {0, 1000, 65535}},
    {"<u4", {0, 70000, 4294967295.0}},
    {"<u8", {0, 8589934601.0, 18446744073709549568.0}},
    {"|b1", {0, 1, 1}},
};

TEST(NpyCodec, EveryDtypeRoundTripsItsExtremes) {
  for (const DtypeCase& c : kCases) {
    const NpyArray written{{3}, c.extremes, c.dtype};
    const NpyArray read = parse_npy(npy_bytes(written), c.dtype);
    EXPECT_EQ(read.dtype, c.dtype);
    EXPECT_EQ(read.shape, written.shape);
    EXPECT_EQ(read.data, written.data) << c.dtype;
  }
}

TEST(NpyCodec, RefusesValuesTheDtypeCannotHold) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::pair<const char*, double> cases[] = {
      {"|u1", 256},  {"|u1", -1},  {"<u4", -1},   {"<i4", 1.5},          {"<i4", 2147483648.0}, {"|b1", 2},
      {"<i8", nan},  {"<u8", 18446744073709551616.0}, {"<i8", 9223372036854775808.0},      {"<f4", 1e39},
  };
  for (const auto& [dtype, value] : cases)
    EXPECT_THROW(encode_npy_data(NpyArray{{1}, {value}, dtype}), Error) << dtype << " " << value;
  // Infinities and NaN are floats' own values.
  EXPECT_NO_THROW(encode_npy_data(NpyArray{{2}, {nan, -INFINITY}, "<f4"}));
}

TEST(NpyCodec, DecodeNeedsExactlyTheBytesTheShapeNeeds) {
  const std::string eight(8, '\0');
  EXPECT_EQ(decode_npy_data("<f4", {2}, false, eight, "x").data, (std::vector<double>{0, 0}));
  EXPECT_THROW(decode_npy_data("<f4", {3}, false, eight, "x"), Error);
  EXPECT_THROW(decode_npy_data("<f4", {1}, false, eight, "x"), Error);
  EXPECT_THROW(decode_npy_data("<f4", {size_t{1} << 40, size_t{1} << 40}, false, eight, "x"), Error);
  EXPECT_THROW(decode_npy_data(">f4", {2}, false, eight, "x"), Error);
}

TEST(NpyCodec, DecodesFortranOrderIntoCOrder) {
  // Column-major bytes of [[1, 2, 3], [4, 5, 6]].
  const float column_major[] = {1, 4, 2, 5, 3, 6};
  const std::string raw(reinterpret_cast<const char*>(column_major), sizeof column_major);
  EXPECT_EQ(decode_npy_data("<f4", {2, 3}, true, raw, "x").data, (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

}  // namespace
}  // namespace troupe
