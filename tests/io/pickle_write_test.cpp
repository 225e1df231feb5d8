#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "data/pickle.h"
#include "io_test_util.h"

namespace troupe::data {
namespace {

using troupe::testing::ramp;
using troupe::testing::temp_path;
using Type = PickleValue::Type;

const std::vector<int64_t> kIntegers = {0,          255,       256, -1, 2147483647, -2147483648LL, 2147483648LL,
                                        std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()};

NpyArray array_of(std::vector<size_t> shape, std::string dtype, std::vector<double> data) {
  return NpyArray{std::move(shape), std::move(data), std::move(dtype)};
}

// What Troupe-Synth writes for a sequence, plus every other kind the writer handles.
PickleValue synth_sequence() {
  PickleValue seq = PickleValue::dict();
  seq.set("smpl_poses", PickleValue::array(array_of({2, 3, 72}, "<f4", ramp(432, 0.125, -3.0))));
  seq.set("root_trans", PickleValue::array(array_of({2, 3, 3}, "<f8", ramp(18, 0.5, -1.25))));
  seq.set("smpl_betas", PickleValue::array(array_of({2, 10}, "<f4", std::vector<double>(20, 0.0))));
  PickleValue meta = PickleValue::dict();
  meta.set("orig_start", PickleValue::integer(0));
  meta.set("orig_end", PickleValue::integer(3));
  meta.set("fps", PickleValue::real(30.0));
  meta.set("style", PickleValue::str("T\xc3\xa4nzer \xe2\x99\xaa"));
  meta.set("seed", PickleValue());
  seq.set("meta", meta);
  PickleList ints;
  for (int64_t i : kIntegers) ints.push_back(PickleValue::integer(i));
  seq.set("integers", PickleValue::list(ints));
  seq.set("pair", PickleValue::tuple({PickleValue::boolean(true), PickleValue::real(-0.25)}));
  seq.set("quad", PickleValue::tuple({PickleValue::integer(1), PickleValue::integer(2), PickleValue::integer(3),
                                      PickleValue::integer(4)}));
  seq.set("long_name", PickleValue::str(std::string(300, 'y')));
  seq.set("blob", PickleValue::bytes(std::string(300, '\x01') + std::string("\x00\xff", 2)));
  seq.set("contacts", PickleValue::array(array_of({2, 2}, "|b1", {1, 0, 0, 1})));
  seq.set("formation", PickleValue::array(array_of({3}, "<i8", {-4, 0, 1099511627777.0})));
  seq.set("empty", PickleValue::array(array_of({0, 3}, "<f4", {})));
  seq.set("zero_d", PickleValue::array(array_of({}, "<f8", {2.5})));
  return seq;
}

void expect_same_array(const PickleValue& got, const NpyArray& want) {
  ASSERT_EQ(got.type(), Type::kArray);
  EXPECT_EQ(got.as_array().shape, want.shape);
  EXPECT_EQ(got.as_array().dtype, want.dtype);
  EXPECT_EQ(got.as_array().data, want.data);
}

TEST(PickleWrite, OurReaderReadsBackEverything) {
  const PickleValue want = synth_sequence();
  const PickleValue got = parse_pickle(pickle_bytes(want), "synth.pkl");
  ASSERT_EQ(got.as_dict().size(), want.as_dict().size());
  for (size_t i = 0; i < want.as_dict().size(); ++i)
    EXPECT_EQ(got.as_dict()[i].first.as_str(), want.as_dict()[i].first.as_str());
  for (const char* key : {"smpl_poses", "root_trans", "smpl_betas", "contacts", "formation", "empty", "zero_d"})
    expect_same_array(got.at(key), want.at(key).as_array());
  const PickleValue& meta = got.at("meta");
  EXPECT_EQ(meta.at("orig_end").as_int(), 3);
  EXPECT_EQ(meta.at("fps").type(), Type::kFloat);
  EXPECT_EQ(meta.at("fps").as_float(), 30.0);
  EXPECT_EQ(meta.at("style").as_str(), want.at("meta").at("style").as_str());
  EXPECT_EQ(meta.at("seed").type(), Type::kNone);
  const PickleList& ints = got.at("integers").as_list();
  ASSERT_EQ(ints.size(), kIntegers.size());
  for (size_t i = 0; i < ints.size(); ++i) EXPECT_EQ(ints[i].as_int(), kIntegers[i]);
  EXPECT_EQ(got.at("pair").type(), Type::kTuple);
  EXPECT_TRUE(got.at("pair").as_list()[0].as_bool());
  EXPECT_EQ(got.at("pair").as_list()[1].as_float(), -0.25);
  EXPECT_EQ(got.at("quad").as_list().size(), 4u);
  EXPECT_EQ(got.at("quad").as_list()[3].as_int(), 4);
  EXPECT_EQ(got.at("long_name").as_str(), std::string(300, 'y'));
  EXPECT_EQ(got.at("blob").as_bytes(), want.at("blob").as_bytes());
}

TEST(PickleWrite, WritesProtocol4) {
  const std::string bytes = pickle_bytes(PickleValue::integer(1));
  EXPECT_EQ(bytes, std::string("\x80\x04K\x01.", 5));
}

// The independent check: CPython's own unpickler with NumPy, asserting against the same formulas.
constexpr char kPythonCheck[] = R"(
import pickle, sys
import numpy as np
d = pickle.load(open(sys.argv[1], 'rb'))
def ramp(n, scale, offset): return (np.arange(n) % 61) * scale + offset
assert list(d) == ['smpl_poses', 'root_trans', 'smpl_betas', 'meta', 'integers', 'pair', 'quad', 'long_name',
                   'blob', 'contacts', 'formation', 'empty', 'zero_d'], list(d)
p = d['smpl_poses']
assert type(p) is np.ndarray and p.dtype == np.float32 and p.shape == (2, 3, 72), (p.dtype, p.shape)
assert (p.ravel() == ramp(432, 0.125, -3.0)).all()
t = d['root_trans']
assert t.dtype == np.float64 and t.shape == (2, 3, 3) and (t.ravel() == ramp(18, 0.5, -1.25)).all()
assert d['smpl_betas'].dtype == np.float32 and not d['smpl_betas'].any()
assert d['meta'] == {'orig_start': 0, 'orig_end': 3, 'fps': 30.0, 'style': 'Tänzer ♪', 'seed': None}, d['meta']
assert type(d['meta']['fps']) is float
assert d['integers'] == [0, 255, 256, -1, 2**31 - 1, -2**31, 2**31, -2**63, 2**63 - 1], d['integers']
assert d['pair'] == (True, -0.25) and d['quad'] == (1, 2, 3, 4)
assert d['long_name'] == 'y' * 300 and d['blob'] == b'\x01' * 300 + b'\x00\xff'
c = d['contacts']
assert c.dtype == np.bool_ and c.tolist() == [[True, False], [False, True]]
f = d['formation']
assert f.dtype == np.int64 and f.tolist() == [-4, 0, 2**40 + 1]
assert d['empty'].dtype == np.float32 and d['empty'].shape == (0, 3)
assert d['zero_d'].shape == () and d['zero_d'] == 2.5
)";

TEST(PickleWrite, CPythonAndNumpyLoadOurPickle) {
  TROUPE_REQUIRE_PYTHON(python);
  const std::string path = temp_path("synth.pkl");
  write_pickle(path, synth_sequence());
  EXPECT_TRUE(troupe::testing::python_accepts(python, kPythonCheck, path));
  std::filesystem::remove(path);
}

TEST(PickleWrite, RefusesValuesTheDtypeCannotHoldAndWritesNothing) {
  const std::string path = temp_path("bad.pkl");
  std::filesystem::remove(path);
  PickleValue seq = PickleValue::dict();
  seq.set("frames", PickleValue::array(array_of({2}, "<i8", {1, 1.5})));
  try {
    write_pickle(path, seq);
    FAIL() << "wrote 1.5 as int64";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("index 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(pickle_bytes(PickleValue::array(array_of({1}, "<c8", {1}))), Error);
  EXPECT_THROW(pickle_bytes(PickleValue::array(array_of({2}, "<f4", {1}))), Error);  // shape needs 2 values
}

TEST(PickleWrite, RefusesNestingItCouldNotReadBack) {
  PickleValue outer = PickleValue::list({PickleValue::integer(7)});
  for (size_t levels = 1; levels < kMaxPickleDepth; ++levels) outer = PickleValue::list({outer});
  EXPECT_EQ(parse_pickle(pickle_bytes(outer), "deepest.pkl").type(), Type::kList);
  EXPECT_THROW(pickle_bytes(PickleValue::list({outer})), Error);
  PickleValue cycle = PickleValue::dict();
  cycle.set("self", cycle);
  EXPECT_THROW(pickle_bytes(cycle), Error);
  cycle.set("self", PickleValue());  // break the cycle so the test does not leak it
}

}  // namespace
}  // namespace troupe::data
