#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/pickle.h"
#include "data/pickle_opcodes.h"

namespace troupe::data {

using Type = PickleValue::Type;

namespace {

namespace o = opcode;
constexpr int kProtocol = 4;

// Emits protocol-4 opcodes. No memo and no framing: both are optional for the loader, and a
// writer without them cannot get a memo index wrong.
class PickleWriter {
 public:
  std::string finish(const PickleValue& root) {
    op(o::kProto);
    op(kProtocol);
    value(root, 0);
    op(o::kStop);
    return std::move(out_);
  }

 private:
  void op(uint8_t code) { out_.push_back(static_cast<char>(code)); }

  void little_endian(uint64_t v, size_t n) {
    for (size_t i = 0; i < n; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }

  // One length-prefixed payload, with the shortest of the three opcodes that can hold it.
  void sized(uint8_t op1, uint8_t op4, uint8_t op8, const std::string& data) {
    if (data.size() < 256) {
      op(op1);
      little_endian(data.size(), 1);
    } else if (data.size() <= 0xFFFFFFFFu) {
      op(op4);
      little_endian(data.size(), 4);
    } else {
      op(op8);
      little_endian(data.size(), 8);
    }
    out_ += data;
  }

  void str(const std::string& utf8) { sized(o::kShortBinUnicode, o::kBinUnicode, o::kBinUnicode8, utf8); }
  void bytes(const std::string& data) { sized(o::kShortBinBytes, o::kBinBytes, o::kBinBytes8, data); }

  void integer(int64_t v) {
    if (v >= 0 && v < 256) {
      op(o::kBinInt1);
      little_endian(static_cast<uint64_t>(v), 1);
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      op(o::kBinInt);
      little_endian(static_cast<uint32_t>(static_cast<int32_t>(v)), 4);
    } else {
      op(o::kLong1);  // eight two's-complement bytes hold any int64
      op(8);
      little_endian(static_cast<uint64_t>(v), 8);
    }
  }

  void real(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    op(o::kBinFloat);
    for (int i = 7; i >= 0; --i) out_.push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));  // big-endian
  }

  void global(const std::string& module, const std::string& name) {
    str(module);
    str(name);
    op(o::kStackGlobal);
  }

  void tuple_of(const PickleList& items, size_t depth) {
    if (items.empty()) return op(o::kEmptyTuple);
    if (items.size() > 3) op(o::kMark);
    for (const PickleValue& item : items) value(item, depth + 1);
    op(items.size() > 3 ? o::kTuple : static_cast<uint8_t>(o::kTuple1 + items.size() - 1));
  }

  void list_of(const PickleList& items, size_t depth) {
    op(o::kEmptyList);
    if (items.empty()) return;
    op(o::kMark);
    for (const PickleValue& item : items) value(item, depth + 1);
    op(o::kAppends);
  }

  void dict_of(const PickleItems& items, size_t depth) {
    op(o::kEmptyDict);
    if (items.empty()) return;
    op(o::kMark);
    for (const auto& [key, v] : items) {
      value(key, depth + 1);
      value(v, depth + 1);
    }
    op(o::kSetItems);
  }

  // numpy.dtype(code, False, True) with the state NumPy's own pickles carry (version 3).
  void dtype(const std::string& descr) {
    global("numpy", "dtype");
    str(descr.substr(1));
    op(o::kNewFalse);
    op(o::kNewTrue);
    op(o::kTuple3);
    op(o::kReduce);
    op(o::kMark);
    integer(3);
    str(descr.substr(0, 1));
    for (int i = 0; i < 3; ++i) op(o::kNone);  // no subarray, names or fields
    integer(-1);                                // element size and alignment: implied by the type
    integer(-1);
    integer(0);                                 // flags
    op(o::kTuple);
    op(o::kBuild);
  }

  // As NumPy pickles an ndarray for protocols 2-4: _reconstruct(ndarray, (0,), b'b'), then BUILD
  // with (1, shape, dtype, is_fortran=False, raw C-order bytes).
  void array(const NpyArray& a) {
    const std::string raw = encode_npy_data(a);
    global("numpy.core.multiarray", "_reconstruct");
    global("numpy", "ndarray");
    integer(0);
    op(o::kTuple1);
    bytes("b");
    op(o::kTuple3);
    op(o::kReduce);
    op(o::kMark);
    integer(1);
    PickleList dims;
    for (size_t d : a.shape) dims.push_back(PickleValue::integer(static_cast<int64_t>(d)));
    tuple_of(dims, 0);
    dtype(a.dtype);
    op(o::kNewFalse);
    bytes(raw);
    op(o::kTuple);
    op(o::kBuild);
  }

  void value(const PickleValue& v, size_t depth) {
    const bool container = v.type() == Type::kList || v.type() == Type::kTuple || v.type() == Type::kDict;
    if (container && depth >= kMaxPickleDepth)  // the reader's limit: kMaxPickleDepth levels of containers
      throw Error("value nested deeper than " + std::to_string(kMaxPickleDepth) + " levels (or recursive)");
    switch (v.type()) {
      case Type::kNone: return op(o::kNone);
      case Type::kBool: return op(v.as_bool() ? o::kNewTrue : o::kNewFalse);
      case Type::kInt: return integer(v.as_int());
      case Type::kFloat: return real(v.as_float());
      case Type::kStr: return str(v.as_str());
      case Type::kBytes: return bytes(v.as_bytes());
      case Type::kList: return list_of(v.as_list(), depth);
      case Type::kTuple: return tuple_of(v.as_list(), depth);
      case Type::kDict: return dict_of(v.as_dict(), depth);
      case Type::kArray: return array(v.as_array());
      case Type::kInternal: break;
    }
    throw Error(std::string("cannot pickle a ") + type_name(v.type()));
  }

  std::string out_;
};

}  // namespace

std::string pickle_bytes(const PickleValue& value) { return PickleWriter().finish(value); }

void write_pickle(const std::string& path, const PickleValue& value) {
  std::string bytes;
  try {
    bytes = pickle_bytes(value);
  } catch (const Error& e) {
    fail_file(path, e.what());
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace troupe::data
