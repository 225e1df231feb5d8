#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "data/pickle.h"
#include "io_test_util.h"

namespace troupe::data {
namespace {

using troupe::testing::fixture;
using troupe::testing::ramp;
using troupe::testing::read_bytes;
using Type = PickleValue::Type;
using Shape = std::vector<size_t>;
using namespace std::string_literals;  // the hand-made pickles hold NUL bytes

// The command the malicious fixtures carry (make_fixtures.py PWNED_MARKER).
constexpr char kPwnedMarker[] = "/tmp/troupe_pickle_fixture_pwned";

std::vector<std::string> keys_of(const PickleValue& dict) {
  std::vector<std::string> keys;
  for (const auto& item : dict.as_dict()) keys.push_back(item.first.as_str());
  return keys;
}

void expect_array(const PickleValue& v, const Shape& shape, const std::string& dtype,
                  const std::vector<double>& values) {
  ASSERT_EQ(v.type(), Type::kArray);
  const NpyArray& a = v.as_array();
  EXPECT_EQ(a.shape, shape);
  EXPECT_EQ(a.dtype, dtype);
  EXPECT_EQ(a.data, values);
}

std::string error_of(const std::string& bytes, const std::string& name = "test.pkl") {
  try {
    parse_pickle(bytes, name);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class PickleFixture : public ::testing::TestWithParam<int> {
 protected:
  std::string path(const std::string& stem) const {
    return fixture("pickle/" + stem + "_p" + std::to_string(GetParam()) + ".pkl");
  }
};

void expect_aioz_motion(const PickleValue& seq) {
  EXPECT_EQ(keys_of(seq), (std::vector<std::string>{"smpl_poses", "root_trans", "smpl_betas", "meta"}));
  expect_array(seq.at("smpl_poses"), {2, 5, 72}, "<f4", ramp(720, 0.125, -3.0));
  expect_array(seq.at("root_trans"), {2, 5, 3}, "<f4", ramp(30, 0.5, -1.25));
  expect_array(seq.at("smpl_betas"), {2, 10}, "<f4", ramp(20, 0.0625, 0.0));
  EXPECT_EQ(seq.at("meta").at("orig_start").as_int(), 829);
  EXPECT_EQ(seq.at("meta").at("orig_end").as_int(), 1650);
}

TEST_P(PickleFixture, ReadsAiozMotionLayout) { expect_aioz_motion(read_pickle(path("aioz_motion"))); }

TEST_P(PickleFixture, ReadsPlainPythonValues) {
  const PickleValue v = read_pickle(path("values"));
  EXPECT_EQ(v.at("none").type(), Type::kNone);
  EXPECT_TRUE(v.at("true").as_bool());
  EXPECT_FALSE(v.at("false").as_bool());
  EXPECT_EQ(v.at("small_int").as_int(), 7);
  EXPECT_EQ(v.at("neg_int").as_int(), -300);
  EXPECT_EQ(v.at("int32_max").as_int(), 2147483647);
  EXPECT_EQ(v.at("big_neg_int").as_int(), -1099511627779LL);
  EXPECT_EQ(v.at("int64_max").as_int(), 9223372036854775807LL);
  EXPECT_EQ(v.at("float").as_float(), -2.5e-3);
  EXPECT_EQ(v.at("str").as_str(), "r-7Z1Tg_Sbw_04_829_1650");
  EXPECT_EQ(v.at("unicode").as_str(), "T\xc3\xa4nzer \xe2\x99\xaa \xe8\x88\x9e");
  EXPECT_EQ(v.at("long_str").as_str(), std::string(300, 'x'));
  std::string all_bytes;
  for (int b = 0; b < 256; ++b) all_bytes.push_back(static_cast<char>(b));
  EXPECT_EQ(v.at("bytes").as_bytes(), all_bytes);
  EXPECT_EQ(v.at("empty_bytes").as_bytes(), "");
}

TEST_P(PickleFixture, ReadsContainers) {
  const PickleValue v = read_pickle(path("values"));
  const PickleValue& list = v.at("list");
  ASSERT_EQ(list.type(), Type::kList);
  ASSERT_EQ(list.as_list().size(), 4u);
  EXPECT_EQ(list.as_list()[0].as_int(), 1);
  EXPECT_EQ(list.as_list()[1].as_str(), "two");
  EXPECT_EQ(list.as_list()[2].type(), Type::kFloat);
  EXPECT_EQ(list.as_list()[2].as_float(), 3.0);
  EXPECT_EQ(list.as_list()[3].type(), Type::kNone);
  const PickleValue& tuple = v.at("tuple");
  ASSERT_EQ(tuple.type(), Type::kTuple);
  EXPECT_EQ(tuple.as_list()[1].as_str(), "a");
  EXPECT_EQ(tuple.as_list()[2].as_float(), 2.5);
  EXPECT_EQ(v.at("empty_tuple").type(), Type::kTuple);
  EXPECT_TRUE(v.at("empty_tuple").as_list().empty());
  const PickleList& b = v.at("nested").at("a").at("b").as_list();
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1].as_list()[1].as_list()[0].as_int(), 3);

  const PickleItems& other = v.at("other_keys").as_dict();
  ASSERT_EQ(other.size(), 3u);
  EXPECT_EQ(other[0].first.as_int(), 1);
  EXPECT_EQ(other[0].second.as_str(), "one");
  EXPECT_EQ(other[1].first.as_int(), -2);
  ASSERT_EQ(other[2].first.type(), Type::kTuple);
  EXPECT_EQ(other[2].first.as_list()[1].as_str(), "x");
  EXPECT_EQ(other[2].second.as_str(), "tuple key");

  // One list referenced twice in the file (the memo) is one list here, as in Python.
  const PickleList& shared = v.at("shared").as_list();
  EXPECT_EQ(&shared[0].as_list(), &shared[1].as_list());
  EXPECT_EQ(shared[0].as_list()[1].as_int(), 2);
}

TEST_P(PickleFixture, ReadsNumpyArraysOfEveryDtypeAndOrder) {
  const PickleValue v = read_pickle(path("values"));
  expect_array(v.at("f32_c"), {2, 3, 4}, "<f4", ramp(24, 0.5, -3.0));
  expect_array(v.at("f64_fortran"), {3, 4}, "<f8", ramp(12, 1.5, 0.25));
  expect_array(v.at("f32_fortran3d"), {2, 3, 4}, "<f4", ramp(24, 0.25, 1.0));
  expect_array(v.at("i64"), {3}, "<i8", {-1099511627776.0, 0.0, 1099511627777.0});
  expect_array(v.at("i32"), {2, 3}, "<i4", ramp(6, 1, -3));
  expect_array(v.at("i16"), {4}, "<i2", ramp(4, -7, 2));
  expect_array(v.at("i8"), {5}, "|i1", ramp(5, 2, -60));
  expect_array(v.at("u8"), {6}, "|u1", ramp(6, 4, 3));
  expect_array(v.at("u16"), {3}, "<u2", ramp(3, 1000, 1));
  expect_array(v.at("u32"), {3}, "<u4", ramp(3, 70000, 5));
  expect_array(v.at("u64"), {3}, "<u8", ramp(3, 8589934592.0, 9));
  expect_array(v.at("bool"), {3}, "|b1", {1, 0, 1});
  expect_array(v.at("empty"), {0, 3}, "<f4", {});
  expect_array(v.at("zero_d"), {}, "<f8", {3.25});
  // ramp((4, 5))[:, ::2]: a non-contiguous view, which NumPy pickles as a C-order copy.
  expect_array(v.at("strided"), {4, 3}, "<f8", {0, 2, 4, 5, 7, 9, 10, 12, 14, 15, 17, 19});
}

TEST_P(PickleFixture, ReadsNumpyScalarsAsPythonNumbers) {
  const PickleValue v = read_pickle(path("values"));
  EXPECT_EQ(v.at("np_f32").type(), Type::kFloat);
  EXPECT_EQ(v.at("np_f32").as_float(), 1.5);
  EXPECT_EQ(v.at("np_f64").as_float(), 0.1);
  EXPECT_EQ(v.at("np_i64").type(), Type::kInt);
  EXPECT_EQ(v.at("np_i64").as_int(), -9);
  EXPECT_EQ(v.at("np_bool").type(), Type::kBool);
  EXPECT_TRUE(v.at("np_bool").as_bool());
}

// A cut anywhere before STOP leaves an incomplete pickle: each prefix must give an Error.
TEST_P(PickleFixture, EveryTruncationIsAnError) {
  for (const std::string stem : {"aioz_motion", "values"}) {
    const std::string bytes = read_bytes(path(stem));
    ASSERT_GT(bytes.size(), 100u);
    for (size_t n = 0; n < bytes.size(); ++n)
      EXPECT_THROW(parse_pickle(bytes.substr(0, n), stem), Error) << stem << " cut at " << n;
  }
}

// Overwriting any byte must give a value or an Error, never a crash or another exception.
TEST_P(PickleFixture, CorruptBytesGiveAValueOrAnError) {
  const std::string original = read_bytes(path("values"));
  size_t errors = 0;
  for (size_t i = 0; i < original.size(); ++i) {
    for (const unsigned char replacement : {0x00, 0x7f, 0xff}) {
      std::string bytes = original;
      bytes[i] = static_cast<char>(replacement);
      try {
        parse_pickle(bytes, "corrupt.pkl");
      } catch (const Error&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, original.size());  // most overwrites hit structure, not payload
}

INSTANTIATE_TEST_SUITE_P(Protocols, PickleFixture, ::testing::Values(2, 3, 4, 5),
                         [](const auto& info) { return "protocol" + std::to_string(info.param); });

TEST(PickleRead, AcceptsNumpy2ModuleNames) {
  const std::string bytes = read_bytes(fixture("pickle/aioz_motion_numpy2_names_p2.pkl"));
  ASSERT_NE(bytes.find("numpy._core.multiarray"), std::string::npos);
  expect_aioz_motion(parse_pickle(bytes, "numpy2.pkl"));
}

TEST(PickleRead, RefusesOsSystemAndRunsNothing) {
  std::filesystem::remove(kPwnedMarker);
  const std::string path = fixture("pickle/evil_os_system_p0.pkl");
  try {
    read_pickle(path);
    FAIL() << "loaded a pickle that calls os.system";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("os.system"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(kPwnedMarker));
}

TEST(PickleRead, RefusesBuiltinsEvalAndRunsNothing) {
  std::filesystem::remove(kPwnedMarker);
  try {
    read_pickle(fixture("pickle/evil_builtins_eval_p4.pkl"));
    FAIL() << "loaded a pickle that calls eval";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("builtins.eval"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(kPwnedMarker));
}

TEST(PickleRead, RefusesOtherGlobalsEvenFromNumpy) {
  EXPECT_NE(error_of("\x80\x02" "cnumpy\nload\n.").find("refused global numpy.load"), std::string::npos);
  EXPECT_NE(error_of("\x80\x02" "c__builtin__\ngetattr\n.").find("__builtin__.getattr"), std::string::npos);
}

TEST(PickleRead, RefusesOpcodesThatReachCode) {
  EXPECT_NE(error_of("\x80\x02(ios\nsystem\n.").find("INST"), std::string::npos);
  EXPECT_NE(error_of("\x80\x02" "\x82\x01.").find("EXT1"), std::string::npos);
  EXPECT_NE(error_of("\x80\x02P1\n.").find("PERSID"), std::string::npos);
  EXPECT_NE(error_of("\x80\x05\x97.").find("NEXT_BUFFER"), std::string::npos);
  EXPECT_NE(error_of("\x80\x02\xfe.").find("unknown opcode 0xfe"), std::string::npos);
}

TEST(PickleRead, ErrorsNameTheFileAndThePosition) {
  const std::string message = error_of("\x80\x02X\x05\x00\x00\x00" "ab"s, "seq_7.pkl");
  EXPECT_NE(message.find("seq_7.pkl"), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
  EXPECT_NE(message.find("byte 2"), std::string::npos) << message;
  EXPECT_THROW(read_pickle("/nonexistent/seq.pkl"), Error);
  EXPECT_THROW(read_pickle(std::filesystem::temp_directory_path().string()), Error);  // a directory
}

TEST(PickleRead, RefusesAListInsideItself) {
  // EMPTY_LIST, BINPUT 0, BINGET 0, APPEND, STOP: l = []; l.append(l)
  EXPECT_NE(error_of("]q\x00h\x00" "a."s).find("recursive"), std::string::npos);
}

std::string nested_lists(size_t depth) {
  return std::string(depth, ']') + std::string(depth - 1, 'a') + ".";
}

TEST(PickleRead, NestingLimitIsExact) {
  EXPECT_EQ(parse_pickle(nested_lists(kMaxPickleDepth), "ok.pkl").type(), Type::kList);
  EXPECT_NE(error_of(nested_lists(kMaxPickleDepth + 1)).find("nested deeper"), std::string::npos);
}

// Half a million levels: destroying such chains recursively overflowed an 8 MB stack from about
// 300,000 levels when the loader did not take them apart first.
TEST(PickleRead, DeepHostileNestingIsAnErrorNotAStackOverflow) {
  constexpr size_t kLevels = 500000;
  EXPECT_NE(error_of(nested_lists(kLevels)).find("nested deeper"), std::string::npos);
  // Nested 1-tuples, two bytes a level, left on the stack when the file is cut short.
  EXPECT_NE(error_of("K\x00"s + std::string(kLevels, '\x85')).find("truncated"), std::string::npos);
}

TEST(PickleRead, RefusesDataThatIsNotData) {
  const std::string bare_dtype = "\x80\x02" "cnumpy\ndtype\nX\x02\x00\x00\x00" "f4\x89\x88\x87R."s;
  EXPECT_NE(error_of(bare_dtype).find("bare numpy.dtype"), std::string::npos);
  const std::string text_dtype = "\x80\x02" "cnumpy\ndtype\nX\x02\x00\x00\x00" "U5\x89\x88\x87R."s;
  EXPECT_NE(error_of(text_dtype).find("unsupported"), std::string::npos);
  EXPECT_NE(error_of("}(]K\x01u.").find("not hashable"), std::string::npos);
  EXPECT_NE(error_of("\x8a\x09\x01\x02\x03\x04\x05\x06\x07\x08\x09.").find("64 bits"), std::string::npos);
}

TEST(PickleRead, DuplicateKeysBehaveAsInPython) {
  // {1: 'a', True: 'b'} is {1: 'b'} in Python: the first key stays, the last value wins.
  const PickleValue d = parse_pickle("}(K\x01X\x01\x00\x00\x00" "a\x88X\x01\x00\x00\x00" "bu."s, "dup.pkl");
  ASSERT_EQ(d.as_dict().size(), 1u);
  EXPECT_EQ(d.as_dict()[0].first.type(), Type::kInt);
  EXPECT_EQ(d.as_dict()[0].second.as_str(), "b");
}

// Checking each new key against all earlier ones would take hours for a hostile dict this size.
TEST(PickleRead, ManyKeysLoadInLinearTime) {
  constexpr int kKeys = 300000;
  std::string bytes = "}(";
  for (int k = 0; k < kKeys; ++k) bytes += "J" + std::string(reinterpret_cast<const char*>(&k), 4) + "N";
  bytes += "J"s + std::string(4, '\0') + "\x88u.";  // key 0 again, now True
  const PickleValue d = parse_pickle(bytes, "keys.pkl");
  ASSERT_EQ(d.as_dict().size(), static_cast<size_t>(kKeys));
  EXPECT_TRUE(d.as_dict()[0].second.as_bool());
  EXPECT_EQ(d.as_dict()[kKeys - 1].first.as_int(), kKeys - 1);
}

// A key of 40 nested pairs, each of the tuple below it twice (DUP, TUPLE2): 83 bytes standing for
// 2^40 values, which hashing and comparing keys would walk one by one (fuzz_aioz's finding).
TEST(PickleRead, AKeyOfSharedTuplesIsRefusedNotWalkedForHours) {
  std::string bytes = "}N";
  for (int level = 0; level < 40; ++level) bytes += "2\x86";
  bytes += "Ns.";
  EXPECT_NE(error_of(bytes).find("test.pkl: dict key holds more than 10000 values"), std::string::npos) << error_of(bytes);
  std::string small = "}N";  // 2^10 values: an ordinary tuple key
  for (int level = 0; level < 10; ++level) small += "2\x86";
  small += "Ns.";
  EXPECT_EQ(parse_pickle(small, "small.pkl").as_dict().size(), 1u);
}

TEST(PickleRead, ReadsSignedIntegerEncodings) {
  EXPECT_EQ(parse_pickle("J\xfe\xff\xff\xff.", "x").as_int(), -2);     // BININT
  EXPECT_EQ(parse_pickle("M\xff\xff.", "x").as_int(), 65535);          // BININT2
  EXPECT_EQ(parse_pickle("\x8a\x00."s, "x").as_int(), 0);  // LONG1, no bytes
  EXPECT_EQ(parse_pickle("\x8a\x02\x00\x80."s, "x").as_int(), -32768);  // LONG1, sign bit set
}

// Opcodes CPython writes only for huge payloads or protocols 0-1, hand-assembled.
TEST(PickleRead, ReadsTheLessCommonOpcodes) {
  EXPECT_EQ(parse_pickle("\x8d\x02\x00\x00\x00\x00\x00\x00\x00hi."s, "x").as_str(), "hi");   // BINUNICODE8
  EXPECT_EQ(parse_pickle("\x8e\x01\x00\x00\x00\x00\x00\x00\x00\xff."s, "x").as_bytes(), "\xff");  // BINBYTES8
  EXPECT_EQ(parse_pickle("\x8b\x01\x00\x00\x00\xff."s, "x").as_int(), -1);                       // LONG4
  const PickleValue list = parse_pickle("(K\x01K\x02l."s, "x");                                        // LIST
  ASSERT_EQ(list.type(), Type::kList);
  EXPECT_EQ(list.as_list()[1].as_int(), 2);
  EXPECT_EQ(parse_pickle("(X\x01\x00\x00\x00" "aK\x01" "d."s, "x").at("a").as_int(), 1);             // DICT
  EXPECT_EQ(parse_pickle("K\x01K\x02" "0."s, "x").as_int(), 1);                                        // POP
  EXPECT_EQ(parse_pickle("(K\x05K\x06" "1K\x07."s, "x").as_int(), 7);                                 // POP_MARK
  const PickleValue pair = parse_pickle("K\x03" "2\x86."s, "x");                                       // DUP
  EXPECT_EQ(pair.as_list()[0].as_int(), 3);
  EXPECT_EQ(pair.as_list()[1].as_int(), 3);
  const PickleValue memo = parse_pickle("K\x09r\x00\x01\x00\x00j\x00\x01\x00\x00\x86."s, "x");  // LONG_BINPUT/GET
  EXPECT_EQ(memo.as_list()[1].as_int(), 9);
  EXPECT_NE(error_of("\x80\x06N.").find("newer than 5"), std::string::npos);
  EXPECT_NE(error_of("h\x03."s).find("memo has no entry 3"), std::string::npos);
  EXPECT_NE(error_of("a."s).find("underflow"), std::string::npos);
}

}  // namespace
}  // namespace troupe::data
