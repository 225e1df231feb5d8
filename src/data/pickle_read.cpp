#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/input.h"
#include "data/pickle.h"
#include "data/pickle_opcodes.h"

namespace troupe::data {

using Type = PickleValue::Type;

namespace {

// The only globals a pickle may name: what NumPy's own pickles use. Each is interpreted by the
// loader below; none is ever looked up or called.
enum class Function { kReconstruct, kNdarray, kDType, kScalar, kFromBuffer, kCodecsEncode, kBytes };

struct KnownGlobal {
  const char* module;
  const char* name;
  Function function;
};

constexpr KnownGlobal kKnownGlobals[] = {
    {"numpy.core.multiarray", "_reconstruct", Function::kReconstruct},  // ndarray, protocols 2-4
    {"numpy", "ndarray", Function::kNdarray},
    {"numpy", "dtype", Function::kDType},
    {"numpy.core.multiarray", "scalar", Function::kScalar},         // numpy scalars (np.float32(1))
    {"numpy.core.numeric", "_frombuffer", Function::kFromBuffer},   // ndarray, protocol 5
    {"_codecs", "encode", Function::kCodecsEncode},                 // bytes, protocol 2
    {"builtins", "bytes", Function::kBytes},                        // empty bytes, protocol 2
};

// NumPy 2 moved numpy.core to numpy._core, and protocol 2 spells Python 3's builtins the Python 2 way.
std::string canonical_module(const std::string& module) {
  const std::string numpy2 = "numpy._core.";
  if (module.rfind(numpy2, 0) == 0) return "numpy.core." + module.substr(numpy2.size());
  if (module == "__builtin__") return "builtins";
  return module;
}

// Opcodes that exist but are refused, named so that the error says what the file tried.
struct RefusedOpcode {
  uint8_t code;
  const char* name;
};
constexpr RefusedOpcode kRefusedOpcodes[] = {
    {'i', "INST"},         {'o', "OBJ"},          {0x92, "NEWOBJ_EX"},       {'P', "PERSID"},
    {'Q', "BINPERSID"},    {0x82, "EXT1"},        {0x83, "EXT2"},            {0x84, "EXT4"},
    {0x97, "NEXT_BUFFER"}, {0x98, "READONLY_BUFFER"}, {0x8f, "EMPTY_SET"},  {0x90, "ADDITEMS"},
    {0x91, "FROZENSET"},   {'I', "INT"},          {'L', "LONG"},             {'F', "FLOAT"},
    {'S', "STRING"},       {'T', "BINSTRING"},    {'U', "SHORT_BINSTRING"},  {'V', "UNICODE"},
    {'p', "PUT"},          {'g', "GET"},
};

std::string hex_byte(uint8_t b) {
  static const char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[b >> 4] + kDigits[b & 15];
}

[[noreturn]] void refuse_opcode(uint8_t code) {
  for (const RefusedOpcode& r : kRefusedOpcodes)
    if (r.code == code)
      throw Error(std::string("refused opcode ") + r.name + " (" + hex_byte(code) +
                  "): Troupe reads only plain values and NumPy arrays");
  throw Error("unknown opcode " + hex_byte(code) + " (corrupt or not a pickle)");
}

// Two's-complement little-endian bytes (LONG1/LONG4 payloads, numpy integer scalars).
int64_t little_endian_integer(const std::string& raw, bool is_signed) {
  if (raw.size() > 8) throw Error("integer does not fit in 64 bits");
  uint64_t u = 0;
  for (size_t i = 0; i < raw.size(); ++i) u |= uint64_t(static_cast<unsigned char>(raw[i])) << (8 * i);
  const size_t bits = 8 * raw.size();
  if (is_signed && bits > 0 && bits < 64 && ((u >> (bits - 1)) & 1)) u |= ~uint64_t{0} << bits;
  if (!is_signed && bits == 64 && (u >> 63)) throw Error("integer does not fit in 64 bits");
  return static_cast<int64_t>(u);
}

// _codecs.encode(text, 'latin1') as protocol 2 stores bytes: each byte was stored as the code point
// of the same value, so the UTF-8 text holds only U+0000..U+00FF.
std::string latin1_from_utf8(const std::string& utf8) {
  std::string out;
  for (size_t i = 0; i < utf8.size(); ++i) {
    const auto b = static_cast<unsigned char>(utf8[i]);
    if (b < 0x80) {
      out.push_back(static_cast<char>(b));
      continue;
    }
    const auto next = i + 1 < utf8.size() ? static_cast<unsigned char>(utf8[i + 1]) : 0;
    if ((b != 0xC2 && b != 0xC3) || (next & 0xC0) != 0x80) throw Error("_codecs.encode text is not Latin-1");
    out.push_back(static_cast<char>(((b & 0x03) << 6) | (next & 0x3F)));
    ++i;
  }
  return out;
}

bool is_number(Type t) { return t == Type::kBool || t == Type::kInt || t == Type::kFloat; }
int64_t integer_of(const PickleValue& v) { return v.type() == Type::kBool ? v.as_bool() : v.as_int(); }
double double_of(const PickleValue& v) { return v.type() == Type::kBool ? v.as_bool() : v.as_float(); }

// Python's dict key equality: True, 1 and 1.0 are one key; ints compare exactly; str never equals bytes.
bool keys_equal(const PickleValue& a, const PickleValue& b) {
  if (is_number(a.type()) && is_number(b.type())) {
    if (a.type() == Type::kFloat || b.type() == Type::kFloat) return double_of(a) == double_of(b);
    return integer_of(a) == integer_of(b);
  }
  if (a.type() != b.type()) return false;
  switch (a.type()) {
    case Type::kNone: return true;
    case Type::kStr: return a.as_str() == b.as_str();
    case Type::kBytes: return a.as_bytes() == b.as_bytes();
    case Type::kTuple: {
      const PickleList& x = a.as_list();
      const PickleList& y = b.as_list();
      return std::equal(x.begin(), x.end(), y.begin(), y.end(), keys_equal);
    }
    default: return false;
  }
}

// Equal keys (keys_equal) hash alike: numbers hash by their value as a double.
size_t key_hash(const PickleValue& key) {
  switch (key.type()) {
    case Type::kBool:
    case Type::kInt:
    case Type::kFloat: return std::hash<double>()(double_of(key));
    case Type::kStr: return std::hash<std::string>()(key.as_str());
    case Type::kBytes: return ~std::hash<std::string>()(key.as_bytes());
    case Type::kTuple: {
      size_t h = key.as_list().size();
      for (const PickleValue& item : key.as_list()) h = h * 1000003 ^ key_hash(item);
      return h;
    }
    default: return 0;
  }
}

// Dict keys are hashed and compared value by value through their tuples. The memo lets a tuple
// hold one tuple twice at no cost in bytes, so a key of a few hundred bytes could stand for 2^100
// values (found by fuzz_aioz): keys are refused past this many values, shared ones counted each
// time they appear.
constexpr size_t kMaxKeyValues = 10000;

// Whether Python could use `v` as a dict key; `depth` bounds the recursion through tuples, and
// `values_left` the values walked (Error when it runs out).
bool hashable(const PickleValue& v, size_t depth, size_t& values_left) {
  if (values_left-- == 0) throw Error("dict key holds more than " + std::to_string(kMaxKeyValues) + " values");
  if (depth > kMaxPickleDepth) return false;
  switch (v.type()) {
    case Type::kNone:
    case Type::kBool:
    case Type::kInt:
    case Type::kFloat:
    case Type::kStr:
    case Type::kBytes: return true;
    case Type::kTuple:
      for (const PickleValue& item : v.as_list())
        if (!hashable(item, depth + 1, values_left)) return false;
      return true;
    default: return false;
  }
}

}  // namespace

struct PickleValue::Internal {
  Function function = Function::kDType;
  std::string dtype_code;  // for a numpy.dtype: kind and size, e.g. "f4"; empty for a function
  char byte_order = '=';   // set by the dtype's BUILD

  bool is_dtype() const { return !dtype_code.empty(); }
};

// A stack machine over the pickle's opcodes that builds values and never runs anything.
class Unpickler {
 public:
  using Internal = PickleValue::Internal;

  Unpickler(const std::string& bytes, const std::string& name) : in_(bytes), name_(name) {}
  ~Unpickler();
  Unpickler(const Unpickler&) = delete;
  Unpickler& operator=(const Unpickler&) = delete;

  PickleValue load();

 private:
  // Input, bounds-checked.
  void need(uint64_t n) const;
  uint8_t byte();
  uint64_t little_endian(size_t n);
  std::string take(uint64_t n);
  std::string line();

  // Stack and memo.
  void push(PickleValue v) { stack_.push_back(std::move(v)); }
  PickleValue pop();
  PickleValue& top();
  PickleList pop_to_mark();
  PickleValue container(PickleValue v);
  PickleValue memo_get(uint64_t index) const;

  bool step(uint8_t op);
  void append(PickleList items);
  void set_items(PickleList flat_pairs);
  PickleValue global(const std::string& module, const std::string& name);
  void stack_global();

  // The recognized functions, applied to their argument tuple.
  PickleValue call(const PickleValue& callable, const PickleValue& args) const;
  const PickleList& arguments(const PickleValue& args, size_t count, const char* function) const;
  PickleValue reconstruct(const PickleList& args) const;
  PickleValue make_dtype(const PickleList& args) const;
  PickleValue scalar(const PickleList& args) const;
  PickleValue from_buffer(const PickleList& args) const;
  PickleValue codecs_encode(const PickleList& args) const;
  void build(PickleValue& target, const PickleValue& state) const;
  void set_array_state(NpyArray& array, const PickleValue& state) const;
  void set_dtype_state(Internal& dtype, const PickleValue& state) const;

  static const Internal* internal(const PickleValue& v);
  static const Internal& dtype(const PickleValue& v);
  static std::string descr(const Internal& dtype);
  static std::vector<size_t> shape(const PickleValue& v);
  static const void* identity(const PickleValue& v);
  static std::vector<const PickleValue*> children(const PickleValue& v);
  void check_result(const PickleValue& root);

  const std::string& in_;
  const std::string& name_;
  size_t pos_ = 0;
  PickleList stack_;
  std::vector<size_t> marks_;  // stack sizes at each MARK
  std::unordered_map<uint64_t, PickleValue> memo_;
  std::vector<PickleValue> containers_;          // every list, tuple and dict made; see ~Unpickler
  std::unordered_set<const void*> kept_;         // those reachable from a result that passed check_result
  // Per dict, key hash -> item index, so that a file with many keys loads in linear time.
  std::unordered_map<const PickleItems*, std::unordered_multimap<size_t, size_t>> key_index_;
};

// A hostile file can build cycles, or chains nested deeply enough that destroying them
// recursively would overflow the stack. Emptying every container the result does not keep,
// while containers_ still owns them all, makes every later destruction shallow.
Unpickler::~Unpickler() {
  for (PickleValue& c : containers_) {
    if (kept_.count(identity(c))) continue;
    if (c.type() == Type::kDict)
      std::get<std::shared_ptr<PickleItems>>(c.storage_)->clear();
    else
      std::get<std::shared_ptr<PickleList>>(c.storage_)->clear();
  }
}

void Unpickler::need(uint64_t n) const {
  if (n > in_.size() - pos_)
    throw Error("truncated: needs " + std::to_string(n) + " more bytes, " + std::to_string(in_.size() - pos_) +
                " left");
}

uint8_t Unpickler::byte() {
  need(1);
  return static_cast<uint8_t>(in_[pos_++]);
}

uint64_t Unpickler::little_endian(size_t n) {
  need(n);
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= uint64_t(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
  pos_ += n;
  return v;
}

std::string Unpickler::take(uint64_t n) {
  need(n);
  std::string s = in_.substr(pos_, n);
  pos_ += n;
  return s;
}

std::string Unpickler::line() {
  const size_t end = in_.find('\n', pos_);
  if (end == std::string::npos) throw Error("truncated: a GLOBAL name has no end of line");
  std::string s = in_.substr(pos_, end - pos_);
  pos_ = end + 1;
  return s;
}

PickleValue Unpickler::pop() {
  if (stack_.empty() || (!marks_.empty() && stack_.size() == marks_.back())) throw Error("stack underflow");
  PickleValue v = std::move(stack_.back());
  stack_.pop_back();
  return v;
}

PickleValue& Unpickler::top() {
  if (stack_.empty() || (!marks_.empty() && stack_.size() == marks_.back())) throw Error("stack underflow");
  return stack_.back();
}

PickleList Unpickler::pop_to_mark() {
  if (marks_.empty()) throw Error("opcode needs a MARK but none is open");
  const size_t mark = marks_.back();
  marks_.pop_back();
  PickleList items(std::make_move_iterator(stack_.begin() + mark), std::make_move_iterator(stack_.end()));
  stack_.resize(mark);
  return items;
}

PickleValue Unpickler::container(PickleValue v) {
  containers_.push_back(v);
  return v;
}

PickleValue Unpickler::memo_get(uint64_t index) const {
  const auto it = memo_.find(index);
  if (it == memo_.end()) throw Error("memo has no entry " + std::to_string(index));
  return it->second;
}

void Unpickler::append(PickleList items) {
  PickleValue& target = top();
  if (target.type() != Type::kList) throw Error(std::string("APPEND to a ") + type_name(target.type()));
  auto& list = *std::get<std::shared_ptr<PickleList>>(target.storage_);
  for (PickleValue& item : items) list.push_back(std::move(item));
}

void Unpickler::set_items(PickleList flat_pairs) {
  PickleValue& target = top();
  if (target.type() != Type::kDict) throw Error(std::string("SETITEM on a ") + type_name(target.type()));
  if (flat_pairs.size() % 2 != 0) throw Error("SETITEMS with a key but no value");
  auto& items = *std::get<std::shared_ptr<PickleItems>>(target.storage_);
  auto& index = key_index_[&items];
  for (size_t i = 0; i < flat_pairs.size(); i += 2) {
    PickleValue& key = flat_pairs[i];
    size_t values_left = kMaxKeyValues;  // what key_hash and keys_equal then walk is bounded too
    if (!hashable(key, 0, values_left)) throw Error(std::string("dict key of type ") + type_name(key.type()) + " is not hashable");
    const size_t hash = key_hash(key);
    const auto [first, last] = index.equal_range(hash);
    const auto same =
        std::find_if(first, last, [&](const auto& entry) { return keys_equal(items[entry.second].first, key); });
    if (same != last) {
      items[same->second].second = std::move(flat_pairs[i + 1]);
    } else {
      index.emplace(hash, items.size());
      items.emplace_back(std::move(key), std::move(flat_pairs[i + 1]));
    }
  }
}

PickleValue Unpickler::global(const std::string& module, const std::string& name) {
  const std::string canonical = canonical_module(module);
  for (const KnownGlobal& g : kKnownGlobals) {
    if (canonical == g.module && name == g.name) {
      auto object = std::make_shared<Internal>();
      object->function = g.function;
      return PickleValue(Type::kInternal, object);
    }
  }
  throw Error("refused global " + clip(module + "." + name, kQuoteChars) +
              ": Troupe loads only plain values and NumPy arrays and never runs code from a pickle");
}

void Unpickler::stack_global() {
  const PickleValue name = pop();
  const PickleValue module = pop();
  if (name.type() != Type::kStr || module.type() != Type::kStr) throw Error("STACK_GLOBAL needs two str");
  push(global(module.as_str(), name.as_str()));
}

// Returns false at STOP.
bool Unpickler::step(uint8_t op) {
  namespace o = opcode;
  switch (op) {
    case o::kProto:
      if (byte() > o::kHighestProtocol) throw Error("pickle protocol newer than 5");
      return true;
    case o::kFrame: little_endian(8); return true;  // framing only groups opcodes
    case o::kStop: return false;
    case o::kMark: marks_.push_back(stack_.size()); return true;
    case o::kPop: pop(); return true;
    case o::kPopMark: pop_to_mark(); return true;
    case o::kDup: push(top()); return true;
    case o::kNone: push(PickleValue()); return true;
    case o::kNewTrue: push(PickleValue::boolean(true)); return true;
    case o::kNewFalse: push(PickleValue::boolean(false)); return true;
    case o::kBinInt: push(PickleValue::integer(static_cast<int32_t>(little_endian(4)))); return true;
    case o::kBinInt1: push(PickleValue::integer(byte())); return true;
    case o::kBinInt2: push(PickleValue::integer(static_cast<int64_t>(little_endian(2)))); return true;
    case o::kLong1: push(PickleValue::integer(little_endian_integer(take(byte()), true))); return true;
    case o::kLong4: {
      const auto n = static_cast<int32_t>(little_endian(4));
      if (n < 0) throw Error("LONG4 with a negative length");
      push(PickleValue::integer(little_endian_integer(take(static_cast<uint64_t>(n)), true)));
      return true;
    }
    case o::kBinFloat: {
      need(8);
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | static_cast<unsigned char>(in_[pos_ + i]);  // big-endian
      pos_ += 8;
      double v;
      std::memcpy(&v, &bits, sizeof v);
      push(PickleValue::real(v));
      return true;
    }
    case o::kShortBinUnicode: push(PickleValue::str(take(byte()))); return true;
    case o::kBinUnicode: push(PickleValue::str(take(little_endian(4)))); return true;
    case o::kBinUnicode8: push(PickleValue::str(take(little_endian(8)))); return true;
    case o::kShortBinBytes: push(PickleValue::bytes(take(byte()))); return true;
    case o::kBinBytes: push(PickleValue::bytes(take(little_endian(4)))); return true;
    case o::kBinBytes8:
    case o::kByteArray8: push(PickleValue::bytes(take(little_endian(8)))); return true;
    case o::kEmptyList: push(container(PickleValue::list())); return true;
    case o::kList: push(container(PickleValue::list(pop_to_mark()))); return true;
    case o::kEmptyTuple: push(container(PickleValue::tuple())); return true;
    case o::kTuple: push(container(PickleValue::tuple(pop_to_mark()))); return true;
    case o::kTuple1:
    case o::kTuple2:
    case o::kTuple3: {
      PickleList items(op - o::kTuple1 + 1);
      for (size_t i = items.size(); i-- > 0;) items[i] = pop();
      push(container(PickleValue::tuple(std::move(items))));
      return true;
    }
    case o::kEmptyDict: push(container(PickleValue::dict())); return true;
    case o::kDict: {
      PickleList flat = pop_to_mark();
      push(container(PickleValue::dict()));
      set_items(std::move(flat));
      return true;
    }
    case o::kAppend: append({pop()}); return true;
    case o::kAppends: append(pop_to_mark()); return true;
    case o::kSetItem: {
      PickleValue value = pop();
      PickleValue key = pop();
      set_items({std::move(key), std::move(value)});
      return true;
    }
    case o::kSetItems: set_items(pop_to_mark()); return true;
    case o::kBinPut: memo_[byte()] = top(); return true;
    case o::kLongBinPut: memo_[little_endian(4)] = top(); return true;
    case o::kMemoize: memo_[memo_.size()] = top(); return true;
    case o::kBinGet: push(memo_get(byte())); return true;
    case o::kLongBinGet: push(memo_get(little_endian(4))); return true;
    case o::kGlobal: {
      const std::string module = line();
      push(global(module, line()));
      return true;
    }
    case o::kStackGlobal: stack_global(); return true;
    case o::kReduce:
    case o::kNewObj: {  // the recognized classes construct the same either way
      const PickleValue args = pop();
      const PickleValue callable = pop();
      push(call(callable, args));
      return true;
    }
    case o::kBuild: {
      const PickleValue state = pop();
      build(top(), state);
      return true;
    }
    default: refuse_opcode(op);
  }
}

PickleValue Unpickler::load() {
  size_t op_pos = 0;
  try {
    for (;;) {
      op_pos = pos_;
      if (pos_ == in_.size()) throw Error("truncated: ends before STOP");
      if (!step(byte())) break;
    }
    PickleValue result = pop();
    check_result(result);
    return result;
  } catch (const Error& e) {
    fail_file(name_, std::string(e.what()) + " (opcode at byte " + std::to_string(op_pos) + ")");
  }
}

const Unpickler::Internal* Unpickler::internal(const PickleValue& v) {
  return v.type() == Type::kInternal ? std::get<std::shared_ptr<Internal>>(v.storage_).get() : nullptr;
}

const Unpickler::Internal& Unpickler::dtype(const PickleValue& v) {
  const Internal* d = internal(v);
  if (d == nullptr || !d->is_dtype())
    throw Error(std::string("expected a numpy.dtype, found ") + type_name(v.type()));
  return *d;
}

// The .npy type string of a dtype, e.g. "<f4"; NumPy marks single-byte types '|'.
std::string Unpickler::descr(const Internal& dtype) {
  if (dtype.dtype_code.size() == 2 && dtype.dtype_code[1] == '1') return "|" + dtype.dtype_code;
  if (dtype.byte_order == '<' || dtype.byte_order == '=') return "<" + dtype.dtype_code;
  if (dtype.byte_order == '>') throw Error("big-endian NumPy arrays are not supported");
  throw Error(std::string("numpy.dtype with invalid byte order '") + dtype.byte_order + "'");
}

std::vector<size_t> Unpickler::shape(const PickleValue& v) {
  if (v.type() != Type::kTuple) throw Error(std::string("array shape is a ") + type_name(v.type()) + ", not a tuple");
  std::vector<size_t> dims;
  for (const PickleValue& d : v.as_list()) {
    if (d.type() != Type::kInt || d.as_int() < 0) throw Error("array shape holds something other than a size");
    dims.push_back(static_cast<size_t>(d.as_int()));
  }
  return dims;
}

const PickleList& Unpickler::arguments(const PickleValue& args, size_t count, const char* function) const {
  if (args.type() != Type::kTuple || args.as_list().size() != count)
    throw Error(std::string(function) + " expects a tuple of " + std::to_string(count) + " arguments");
  return args.as_list();
}

PickleValue Unpickler::call(const PickleValue& callable, const PickleValue& args) const {
  const Internal* f = internal(callable);
  if (f == nullptr || f->is_dtype())
    throw Error(std::string("REDUCE on a ") + (f ? "numpy.dtype" : type_name(callable.type())) + ", not a function");
  switch (f->function) {
    case Function::kReconstruct: return reconstruct(arguments(args, 3, "_reconstruct"));
    case Function::kDType: return make_dtype(arguments(args, 3, "numpy.dtype"));
    case Function::kScalar: return scalar(arguments(args, 2, "numpy scalar"));
    case Function::kFromBuffer: return from_buffer(arguments(args, 4, "_frombuffer"));
    case Function::kCodecsEncode: return codecs_encode(arguments(args, 2, "_codecs.encode"));
    case Function::kBytes: arguments(args, 0, "bytes"); return PickleValue::bytes("");
    case Function::kNdarray: break;
  }
  throw Error("numpy.ndarray is read only through NumPy's reconstruction functions");
}

// NumPy always passes (ndarray, (0,), b'b') and sets the real content with BUILD: the result is an
// empty int8 array until then, as in NumPy.
PickleValue Unpickler::reconstruct(const PickleList& args) const {
  const Internal* cls = internal(args[0]);
  if (cls == nullptr || cls->is_dtype() || cls->function != Function::kNdarray)
    throw Error("_reconstruct of something other than numpy.ndarray");
  return PickleValue::array(NpyArray{{0}, {}, "|i1"});
}

PickleValue Unpickler::make_dtype(const PickleList& args) const {
  if (args[0].type() != Type::kStr) throw Error("numpy.dtype needs a type string");
  auto d = std::make_shared<Internal>();
  d->dtype_code = args[0].as_str();
  if (d->dtype_code.size() < 2) throw Error("unsupported NumPy dtype '" + d->dtype_code + "'");
  npy_element_size(descr(*d), "numpy.dtype");  // refuse unsupported types where they appear
  return PickleValue(Type::kInternal, d);
}

PickleValue Unpickler::scalar(const PickleList& args) const {
  const Internal& d = dtype(args[0]);
  if (args[1].type() != Type::kBytes) throw Error("numpy scalar without its bytes");
  const std::string& raw = args[1].as_bytes();
  if (raw.size() != npy_element_size(descr(d), "numpy scalar")) throw Error("numpy scalar has the wrong size");
  const char kind = d.dtype_code[0];
  // Integers straight from their bytes: the double in NpyArray would round those above 2^53.
  if (kind == 'i' || kind == 'u') return PickleValue::integer(little_endian_integer(raw, kind == 'i'));
  const double v = decode_npy_data(descr(d), {}, false, raw, "numpy scalar").data[0];
  return kind == 'b' ? PickleValue::boolean(v != 0) : PickleValue::real(v);
}

PickleValue Unpickler::from_buffer(const PickleList& args) const {
  if (args[0].type() != Type::kBytes) throw Error("_frombuffer without a buffer");
  if (args[3].type() != Type::kStr || (args[3].as_str() != "C" && args[3].as_str() != "F"))
    throw Error("_frombuffer order is not 'C' or 'F'");
  const bool fortran = args[3].as_str() == "F";
  const std::string& raw = args[0].as_bytes();
  return PickleValue::array(decode_npy_data(descr(dtype(args[1])), shape(args[2]), fortran, raw, "ndarray"));
}

PickleValue Unpickler::codecs_encode(const PickleList& args) const {
  if (args[0].type() != Type::kStr || args[1].type() != Type::kStr ||
      (args[1].as_str() != "latin1" && args[1].as_str() != "latin-1"))
    throw Error("_codecs.encode is read only as protocol 2 writes bytes: (str, 'latin1')");
  return PickleValue::bytes(latin1_from_utf8(args[0].as_str()));
}

void Unpickler::build(PickleValue& target, const PickleValue& state) const {
  if (target.type() == Type::kArray)
    return set_array_state(*std::get<std::shared_ptr<NpyArray>>(target.storage_), state);
  const Internal* d = internal(target);
  if (d == nullptr || !d->is_dtype()) throw Error(std::string("BUILD on a ") + type_name(target.type()));
  set_dtype_state(*std::get<std::shared_ptr<Internal>>(target.storage_), state);
}

// ndarray.__setstate__: ([version,] shape, dtype, is_fortran, raw bytes).
void Unpickler::set_array_state(NpyArray& array, const PickleValue& state) const {
  if (state.type() != Type::kTuple) throw Error("ndarray state is not a tuple");
  const PickleList& s = state.as_list();
  if (s.size() != 4 && s.size() != 5) throw Error("ndarray state has " + std::to_string(s.size()) + " items");
  const size_t first = s.size() - 4;
  const PickleValue& fortran = s[first + 2];
  const PickleValue& data = s[first + 3];
  if (!(fortran.type() == Type::kBool || fortran.type() == Type::kInt)) throw Error("ndarray order flag is not a bool");
  if (data.type() == Type::kList) throw Error("object arrays are not supported");
  if (data.type() != Type::kBytes) throw Error("ndarray data is not bytes");
  const bool is_fortran = fortran.type() == Type::kBool ? fortran.as_bool() : fortran.as_int() != 0;
  array = decode_npy_data(descr(dtype(s[first + 1])), shape(s[first]), is_fortran, data.as_bytes(), "ndarray");
}

// numpy.dtype.__setstate__: (version, byte order, subarray, names, fields, ...).
void Unpickler::set_dtype_state(Internal& dtype, const PickleValue& state) const {
  if (state.type() != Type::kTuple || state.as_list().size() < 2) throw Error("numpy.dtype state is not a tuple");
  const PickleList& s = state.as_list();
  if (s[1].type() != Type::kStr || s[1].as_str().size() != 1) throw Error("numpy.dtype byte order is not a character");
  if (s.size() > 3 && s[3].type() != Type::kNone) throw Error("structured NumPy dtypes are not supported");
  dtype.byte_order = s[1].as_str()[0];
  descr(dtype);  // refuse a bad byte order here, where it appears
}

const void* Unpickler::identity(const PickleValue& v) {
  switch (v.type()) {
    case Type::kList:
    case Type::kTuple: return std::get<std::shared_ptr<PickleList>>(v.storage_).get();
    case Type::kDict: return std::get<std::shared_ptr<PickleItems>>(v.storage_).get();
    default: return nullptr;
  }
}

std::vector<const PickleValue*> Unpickler::children(const PickleValue& v) {
  std::vector<const PickleValue*> out;
  if (v.type() == Type::kDict) {
    for (const auto& [key, value] : v.as_dict()) {
      out.push_back(&key);
      out.push_back(&value);
    }
  } else {
    for (const PickleValue& item : v.as_list()) out.push_back(&item);
  }
  return out;
}

// Visits everything reachable from `root` once, without recursion, and refuses NumPy helper
// objects, cycles and nesting deeper than kMaxPickleDepth; records the containers it keeps.
void Unpickler::check_result(const PickleValue& root) {
  struct Frame {
    const void* id;
    std::vector<const PickleValue*> children;
    size_t next = 0;
    size_t height = 1;  // levels from this container down: 1 + its tallest child container's
  };
  std::unordered_map<const void*, size_t> height;  // of every finished container
  std::unordered_set<const void*> on_path;
  std::vector<Frame> path;
  const Error too_deep("nested deeper than " + std::to_string(kMaxPickleDepth) + " levels");
  // Descends into an unseen container; returns the height of a finished one, 0 for anything else.
  const auto enter = [&](const PickleValue& v) -> size_t {
    if (v.type() == Type::kInternal) throw Error("the pickle holds a bare numpy.dtype or function, not data");
    const void* id = identity(v);
    if (id == nullptr) return 0;
    if (on_path.count(id)) throw Error("recursive structure (a container inside itself)");
    const auto done = height.find(id);
    if (done != height.end()) return done->second;
    if (path.size() == kMaxPickleDepth) throw too_deep;
    on_path.insert(id);
    path.push_back(Frame{id, children(v)});
    return 0;
  };
  enter(root);
  while (!path.empty()) {
    const size_t depth = path.size();
    if (path.back().next < path.back().children.size()) {
      const size_t seen = enter(*path.back().children[path.back().next++]);
      Frame& parent = path[depth - 1];  // enter may have grown `path`
      parent.height = std::max(parent.height, seen + 1);
      if (depth - 1 + parent.height > kMaxPickleDepth) throw too_deep;
      continue;
    }
    const Frame& done = path.back();
    height[done.id] = done.height;
    on_path.erase(done.id);
    const size_t finished = done.height;
    path.pop_back();
    if (!path.empty()) path.back().height = std::max(path.back().height, finished + 1);
  }
  for (const auto& entry : height) kept_.insert(entry.first);
}

PickleValue parse_pickle(const std::string& bytes, const std::string& name) {
  Unpickler unpickler(bytes, name);
  return unpickler.load();
}

PickleValue read_pickle(const std::string& path) {
  // One read into a buffer of the file's size, since dataset pickles run to megabytes.
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);  // an error for directories too
  std::ifstream in(path, std::ios::binary);
  if (error || !in) fail_file(path, "cannot open (missing, unreadable or not a file)");
  std::string bytes(static_cast<size_t>(size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) fail_file(path, "cannot read");
  return parse_pickle(bytes, path);
}

}  // namespace troupe::data
