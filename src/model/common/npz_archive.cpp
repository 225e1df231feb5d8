#include "model/common/npz_archive.h"

#include <set>

#include "core/error.h"
#include "core/input.h"

namespace troupe::model {
namespace {

// The dtypes Troupe writes: float weights and config doubles, integer fields and buffers, bools.
std::string npy_descr(torch::ScalarType type) {
  switch (type) {
    case torch::kFloat32: return "<f4";
    case torch::kFloat64: return "<f8";
    case torch::kInt64: return "<i8";
    case torch::kBool: return "|b1";
    default: throw Error(std::string("no .npy type for tensors of ") + c10::toString(type));
  }
}

torch::ScalarType scalar_type(const std::string& descr, const std::string& key) {
  if (descr == "<f4") return torch::kFloat32;
  if (descr == "<f8") return torch::kFloat64;
  if (descr == "<i8") return torch::kInt64;
  if (descr == "|b1") return torch::kBool;
  throw Error("'" + quote(key) + "' has dtype " + quote(descr) + ", not one Troupe writes");
}

std::vector<int64_t> tensor_shape(const std::vector<size_t>& shape) { return {shape.begin(), shape.end()}; }

torch::Tensor to_tensor(const NpyArray& array, const std::string& key) {
  const torch::ScalarType type = scalar_type(array.dtype, key);
  // NpyArray holds doubles; every value Troupe writes (float32, int64 below 2^53, bool) is exact in one.
  return torch::tensor(array.data, torch::kFloat64).reshape(tensor_shape(array.shape)).to(type);
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

}  // namespace

void write_tensor(NpzArchiveWriter& archive, const std::string& key, const torch::Tensor& value) {
  NpyArray array;
  array.dtype = npy_descr(value.scalar_type());
  for (int64_t size : value.sizes()) array.shape.push_back(static_cast<size_t>(size));
  const torch::Tensor values = value.detach().to(torch::kCPU, torch::kFloat64).contiguous();
  array.data.assign(values.data_ptr<double>(), values.data_ptr<double>() + values.numel());
  archive.npz.add(key, array);
}

void write_string(NpzArchiveWriter& archive, const std::string& key, const std::string& value) {
  archive.npz.add_string(key, value);
}

void write_int(NpzArchiveWriter& archive, const std::string& key, int64_t value) { archive.npz.add_int64(key, value); }

void write_weights(NpzArchiveWriter& archive, const std::string& key, const torch::nn::Module& module) {
  for (const auto& p : module.named_parameters()) write_tensor(archive, key + "." + p.key(), p.value());
  for (const auto& b : module.named_buffers()) write_tensor(archive, key + "." + b.key(), b.value());
}

bool try_read_tensor(NpzArchiveReader& archive, const std::string& key, torch::Tensor& value) {
  const auto found = archive.npz.arrays.find(key);
  if (found == archive.npz.arrays.end()) {
    if (archive.npz.strings.count(key)) throw Error("'" + key + "' is a string, expected a number or an array");
    return false;
  }
  value = to_tensor(found->second, key);
  return true;
}

bool try_read_string(NpzArchiveReader& archive, const std::string& key, std::string& value) {
  const auto found = archive.npz.strings.find(key);
  if (found == archive.npz.strings.end()) {
    if (archive.npz.arrays.count(key)) throw Error("'" + key + "' is not a string");
    return false;
  }
  value = found->second;
  return true;
}

bool try_read_int(NpzArchiveReader& archive, const std::string& key, int64_t& value) {
  const auto found = archive.npz.arrays.find(key);
  if (found == archive.npz.arrays.end()) {
    if (archive.npz.strings.count(key)) throw Error("'" + key + "' is not an integer");
    return false;
  }
  const NpyArray& array = found->second;
  if (array.dtype != "<i8" || !array.shape.empty()) throw Error("'" + key + "' is not an integer");
  value = static_cast<int64_t>(array.data.at(0));
  return true;
}

int64_t stored_weight_count(NpzArchiveReader& archive, const std::string& key) {
  int64_t values = 0;
  for (const auto& member : archive.npz.arrays) {
    if (starts_with(member.first, key + ".")) values += static_cast<int64_t>(member.second.size());
  }
  return values;
}

void read_weights(NpzArchiveReader& archive, const std::string& key, torch::nn::Module& module,
                  const std::string& what) {
  const std::string prefix = key + ".";
  std::set<std::string> expected;
  torch::NoGradGuard no_grad;
  const auto load = [&](const std::string& name, torch::Tensor& target) {
    expected.insert(prefix + name);
    const auto found = archive.npz.arrays.find(prefix + name);
    if (found == archive.npz.arrays.end()) throw Error(what + ": weight '" + name + "' is missing");
    const NpyArray& stored = found->second;
    const std::vector<int64_t> shape = tensor_shape(stored.shape);
    if (shape != target.sizes().vec() || stored.dtype != npy_descr(target.scalar_type())) {
      throw Error(what + ": weight '" + name + "' is " + quote(stored.dtype) + " " + shape_text(shape) +
                  ", the stored config needs " + npy_descr(target.scalar_type()) + " " + shape_text(target.sizes().vec()));
    }
    target.copy_(to_tensor(stored, prefix + name));
  };
  for (auto& p : module.named_parameters()) load(p.key(), p.value());
  for (auto& b : module.named_buffers()) load(b.key(), b.value());
  for (const auto& member : archive.npz.arrays) {
    if (starts_with(member.first, prefix) && !expected.count(member.first))
      throw Error(what + ": " + quote(member.first) + " is no weight of the stored config");
  }
}

void save_npz_archive(const std::string& path, const CheckpointFormat& format,
                      const std::function<void(NpzArchiveWriter&)>& fill) {
  NpzArchiveWriter archive;
  write_format(archive, format);
  fill(archive);
  archive.npz.write(path);
}

}  // namespace troupe::model
