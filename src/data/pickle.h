#pragma once
// Python pickles without Python: a reader for the plain values and NumPy arrays that dataset files
// hold (AIOZ-GDance motions_smpl/<seq>.pkl), and a writer for the pickles Troupe-Synth produces.
//
// Python's own loader runs whatever callables a pickle names, so a dataset file could run code.
// This one runs nothing: it recognizes the few NumPy and codec functions NumPy's pickles name,
// interprets each of them itself, and refuses every other global and every opcode that could
// reach one (instances, extensions, persistent ids, out-of-band buffers).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/npy.h"

namespace troupe::data {

class PickleValue;
using PickleList = std::vector<PickleValue>;
using PickleItems = std::vector<std::pair<PickleValue, PickleValue>>;  // insertion order, as in Python

// One Python value. Containers and arrays are held by reference, as Python holds objects: a copy
// of a PickleValue shares them, and a list the file references twice is one list here.
class PickleValue {
 public:
  enum class Type { kNone, kBool, kInt, kFloat, kStr, kBytes, kList, kTuple, kDict, kArray, kInternal };
  // kInternal: a NumPy dtype or a recognized function, which exist only while a pickle loads;
  // parse_pickle never returns one and pickle_bytes refuses them.

  PickleValue() = default;  // None
  static PickleValue boolean(bool value);
  static PickleValue integer(int64_t value);
  static PickleValue real(double value);
  static PickleValue str(std::string utf8);
  static PickleValue bytes(std::string data);
  static PickleValue list(PickleList items = {});
  static PickleValue tuple(PickleList items = {});
  static PickleValue dict(PickleItems items = {});
  // Values in array.data; the dtype (array.dtype) says how NumPy stores them.
  static PickleValue array(NpyArray array);

  Type type() const { return type_; }

  // Each accessor throws Error ("expected a dict, found a list") when the value is another type.
  bool as_bool() const;
  int64_t as_int() const;
  double as_float() const;  // a float, or an int widened as Python would
  const std::string& as_str() const;
  const std::string& as_bytes() const;
  const PickleList& as_list() const;  // a list or a tuple
  const PickleItems& as_dict() const;
  const NpyArray& as_array() const;

  // Dict lookup by str key: nullptr when absent; at() throws an Error naming the key.
  const PickleValue* find(const std::string& key) const;
  const PickleValue& at(const std::string& key) const;
  // Sets a str key of a dict, replacing an existing value in place (as Python's d[key] = value).
  void set(const std::string& key, PickleValue value);

  struct Internal;  // defined by the loader

 private:
  friend class Unpickler;
  using Storage = std::variant<std::monostate, bool, int64_t, double, std::string, std::shared_ptr<PickleList>,
                               std::shared_ptr<PickleItems>, std::shared_ptr<NpyArray>, std::shared_ptr<Internal>>;
  PickleValue(Type type, Storage storage) : type_(type), storage_(std::move(storage)) {}
  template <typename T>
  const T& get(Type wanted) const;

  Type type_ = Type::kNone;
  Storage storage_;
};

// "dict", "ndarray", ... for messages.
const char* type_name(PickleValue::Type type);

// Loads pickle protocols 2-5 (and protocol-1 files that stay within the same opcodes). Throws
// Error naming `name` on a refused global or opcode, truncated or corrupt data, nesting deeper
// than kMaxPickleDepth, a recursive structure, or an unsupported NumPy dtype.
PickleValue parse_pickle(const std::string& bytes, const std::string& name);
PickleValue read_pickle(const std::string& path);

// Nesting limit for loading and writing, far beyond what data files hold, so that no hostile
// file can exhaust the stack of code that walks the result.
constexpr size_t kMaxPickleDepth = 200;

// Serializes to protocol 4, which CPython 3.4+ loads with NumPy installed (arrays as NumPy
// pickles them: numpy.core.multiarray._reconstruct and a BUILD state).
std::string pickle_bytes(const PickleValue& value);
// Writes pickle_bytes(value) atomically; throws Error naming `path`.
void write_pickle(const std::string& path, const PickleValue& value);

}  // namespace troupe::data
