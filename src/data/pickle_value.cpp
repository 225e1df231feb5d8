#include "core/error.h"
#include "data/pickle.h"

namespace troupe::data {

using Type = PickleValue::Type;

const char* type_name(Type type) {
  switch (type) {
    case Type::kNone: return "None";
    case Type::kBool: return "bool";
    case Type::kInt: return "int";
    case Type::kFloat: return "float";
    case Type::kStr: return "str";
    case Type::kBytes: return "bytes";
    case Type::kList: return "list";
    case Type::kTuple: return "tuple";
    case Type::kDict: return "dict";
    case Type::kArray: return "ndarray";
    case Type::kInternal: return "NumPy helper object";
  }
  return "unknown";
}

PickleValue PickleValue::boolean(bool value) { return {Type::kBool, value}; }
PickleValue PickleValue::integer(int64_t value) { return {Type::kInt, value}; }
PickleValue PickleValue::real(double value) { return {Type::kFloat, value}; }
PickleValue PickleValue::str(std::string utf8) { return {Type::kStr, std::move(utf8)}; }
PickleValue PickleValue::bytes(std::string data) { return {Type::kBytes, std::move(data)}; }
PickleValue PickleValue::list(PickleList items) {
  return {Type::kList, std::make_shared<PickleList>(std::move(items))};
}
PickleValue PickleValue::tuple(PickleList items) {
  return {Type::kTuple, std::make_shared<PickleList>(std::move(items))};
}
PickleValue PickleValue::dict(PickleItems items) {
  return {Type::kDict, std::make_shared<PickleItems>(std::move(items))};
}
PickleValue PickleValue::array(NpyArray array) {
  return {Type::kArray, std::make_shared<NpyArray>(std::move(array))};
}

namespace {
[[noreturn]] void wrong_type(const char* wanted, Type found) {
  throw Error(std::string("expected ") + wanted + ", found " + type_name(found));
}
}  // namespace

template <typename T>
const T& PickleValue::get(Type wanted) const {
  if (type_ != wanted) wrong_type(type_name(wanted), type_);
  return std::get<T>(storage_);
}

bool PickleValue::as_bool() const { return get<bool>(Type::kBool); }
int64_t PickleValue::as_int() const { return get<int64_t>(Type::kInt); }
const std::string& PickleValue::as_str() const { return get<std::string>(Type::kStr); }
const std::string& PickleValue::as_bytes() const { return get<std::string>(Type::kBytes); }
const PickleItems& PickleValue::as_dict() const { return *get<std::shared_ptr<PickleItems>>(Type::kDict); }
const NpyArray& PickleValue::as_array() const { return *get<std::shared_ptr<NpyArray>>(Type::kArray); }

double PickleValue::as_float() const {
  if (type_ == Type::kInt) return static_cast<double>(std::get<int64_t>(storage_));
  return get<double>(Type::kFloat);
}

const PickleList& PickleValue::as_list() const {
  if (type_ != Type::kList && type_ != Type::kTuple) wrong_type("list or tuple", type_);
  return *std::get<std::shared_ptr<PickleList>>(storage_);
}

const PickleValue* PickleValue::find(const std::string& key) const {
  for (const auto& [k, v] : as_dict())
    if (k.type() == Type::kStr && k.as_str() == key) return &v;
  return nullptr;
}

const PickleValue& PickleValue::at(const std::string& key) const {
  const PickleValue* v = find(key);
  if (v == nullptr) throw Error("dict has no key '" + key + "'");
  return *v;
}

void PickleValue::set(const std::string& key, PickleValue value) {
  as_dict();  // type check
  auto& items = *std::get<std::shared_ptr<PickleItems>>(storage_);
  for (auto& [k, v] : items)
    if (k.type() == Type::kStr && k.as_str() == key) {
      v = std::move(value);
      return;
    }
  items.emplace_back(str(key), std::move(value));
}

}  // namespace troupe::data
