#include "model/common/checkpoint.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.h"

namespace troupe::model {
namespace {

std::map<std::string, std::vector<int64_t>> shapes(const torch::nn::Module& module) {
  std::map<std::string, std::vector<int64_t>> out;
  for (const auto& p : module.named_parameters()) out[p.key()] = p.value().sizes().vec();
  for (const auto& b : module.named_buffers()) out[b.key()] = b.value().sizes().vec();
  return out;
}

}  // namespace

void write_tensor(torch::serialize::OutputArchive& archive, const std::string& key, const torch::Tensor& value) {
  archive.write(key, value);
}

bool try_read_tensor(torch::serialize::InputArchive& archive, const std::string& key, torch::Tensor& value) {
  return archive.try_read(key, value);
}

void write_string(torch::serialize::OutputArchive& archive, const std::string& key, const std::string& value) {
  archive.write(key, c10::IValue(value));
}

bool try_read_string(torch::serialize::InputArchive& archive, const std::string& key, std::string& value) {
  c10::IValue stored;
  if (!archive.try_read(key, stored)) return false;
  if (!stored.isString()) throw Error("'" + key + "' is not a string");
  value = stored.toStringRef();
  return true;
}

void write_int(torch::serialize::OutputArchive& archive, const std::string& key, int64_t value) {
  archive.write(key, c10::IValue(value));
}

bool try_read_int(torch::serialize::InputArchive& archive, const std::string& key, int64_t& value) {
  c10::IValue stored;
  if (!archive.try_read(key, stored)) return false;
  if (!stored.isInt()) throw Error("'" + key + "' is not an integer");
  value = stored.toInt();
  return true;
}

std::string format_problem(bool stamped, const std::string& name, int64_t version, const CheckpointFormat& expected) {
  if (!stamped) return "not a Troupe checkpoint (no format stamp); expected a " + expected.name + " checkpoint";
  if (name != expected.name) return "is a " + quote(name) + " checkpoint, expected a " + expected.name + " checkpoint";
  const std::string versions = " (" + expected.name + " version " + std::to_string(version) + "; this build reads version " +
                               std::to_string(expected.version) + ")";
  if (version > expected.version) return "made by a newer Troupe" + versions + ": update Troupe";
  if (version < expected.version) return "made by an older Troupe" + versions + ": re-train or re-save it";
  return "";
}

std::string config_difference(const std::vector<std::pair<std::string, double>>& a,
                              const std::vector<std::pair<std::string, double>>& b) {
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] == b[i]) continue;
    std::ostringstream out;
    out << a[i].first << ": " << a[i].second << " vs " << b[i].second;
    return out.str();
  }
  return a.size() == b.size() ? "" : "a different set of fields";
}

void write_weights(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& module) {
  torch::serialize::OutputArchive weights;
  module.save(weights);
  archive.write(key, weights);
}

int64_t stored_weight_count(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::serialize::InputArchive weights;
  archive.read(key, weights);
  std::function<int64_t(torch::serialize::InputArchive&)> count = [&](torch::serialize::InputArchive& module) {
    int64_t values = 0;
    for (const std::string& name : module.keys()) {
      torch::Tensor tensor;
      torch::serialize::InputArchive child;
      if (module.try_read(name, tensor)) {
        values += tensor.numel();
      } else if (module.try_read(name, child)) {
        values += count(child);
      }
    }
    return values;
  };
  return count(weights);
}

void check_weights_present(double needed, int64_t stored, const std::string& what) {
  if (needed <= static_cast<double>(stored)) return;
  std::ostringstream problem;
  problem << what << ": its config needs at least " << std::llround(std::min(needed, 1e18)) << " weights, the file holds "
          << stored;
  throw Error(problem.str());
}

void read_weights(torch::serialize::InputArchive& archive, const std::string& key, torch::nn::Module& module,
                  const std::string& what) {
  const auto expected = shapes(module);
  torch::serialize::InputArchive weights;
  archive.read(key, weights);
  module.load(weights);
  if (shapes(module) != expected) throw Error(what + ": weights do not match the stored config");
}

void save_checkpoint(const std::string& path, const CheckpointFormat& format,
                     const std::function<void(torch::serialize::OutputArchive&)>& fill) {
  torch::serialize::OutputArchive archive;
  write_format(archive, format);
  fill(archive);
  write_path_atomically(path, [&](const std::string& tmp) { archive.save_to(tmp); });
}

}  // namespace troupe::model
