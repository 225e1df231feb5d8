#pragma once
// Checkpoint plumbing shared by every saved model and training run:
//
//   * a format name and version stamped into every checkpoint file and checked on load, so an
//     old build refuses a newer file (and the reverse) with a message instead of garbage;
//   * config structs written and read field by field through the config's own field visitor,
//     `visit_config_fields(config, visit)` found by argument-dependent lookup, so saving and
//     loading cannot drift apart (enums are stored as their integer value);
//   * module weights loaded with a shape check;
//   * atomic saves and load errors that name the file.
//
// Two containers share these functions, each with the same set of overloads (write_tensor,
// try_read_tensor, write_int, try_read_int, write_string, try_read_string, write_weights,
// stored_weight_count, read_weights), so that a network's save and load are written once as
// templates over the archive:
//   * torch::serialize archives, for training checkpoints (they also hold optimizer state);
//   * .npz archives (model/common/npz_archive.h), for a model folder's files, which are shared
//     and so untrusted: they are read by Troupe's own bounded reader, not by libtorch.
#include <torch/torch.h>

#include <exception>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/input.h"
#include "core/npz.h"

namespace troupe::model {

// Every checkpoint file starts with these keys.
struct CheckpointFormat {
  std::string name;  // e.g. "troupe-dbn", "troupe-train-motion"
  int64_t version = 1;
};

// The torch::serialize overloads. Strings and integers are stored as IValues (run metadata:
// feature set, seed, step); a try_read_* returns false when the key is absent and throws Error
// when it holds another type.
void write_tensor(torch::serialize::OutputArchive& archive, const std::string& key, const torch::Tensor& value);
bool try_read_tensor(torch::serialize::InputArchive& archive, const std::string& key, torch::Tensor& value);
void write_string(torch::serialize::OutputArchive& archive, const std::string& key, const std::string& value);
bool try_read_string(torch::serialize::InputArchive& archive, const std::string& key, std::string& value);
void write_int(torch::serialize::OutputArchive& archive, const std::string& key, int64_t value);
bool try_read_int(torch::serialize::InputArchive& archive, const std::string& key, int64_t& value);

// A key that must be there: throws Error naming it when absent.
template <class Archive>
std::string read_string(Archive& archive, const std::string& key) {
  std::string value;
  if (!try_read_string(archive, key, value)) throw Error("'" + key + "' is missing");
  return value;
}
template <class Archive>
int64_t read_int(Archive& archive, const std::string& key) {
  int64_t value = 0;
  if (!try_read_int(archive, key, value)) throw Error("'" + key + "' is missing");
  return value;
}
template <class Archive>
torch::Tensor read_tensor(Archive& archive, const std::string& key) {
  torch::Tensor value;
  if (!try_read_tensor(archive, key, value)) throw Error("'" + key + "' is missing");
  return value;
}

inline const std::string kFormatNameKey = "troupe.format";
inline const std::string kFormatVersionKey = "troupe.format_version";

template <class Archive>
void write_format(Archive& archive, const CheckpointFormat& format) {
  write_string(archive, kFormatNameKey, format.name);
  write_int(archive, kFormatVersionKey, format.version);
}

// "" when the stamp is `expected`, else why not: no stamp, another format's stamp, or another
// version ("made by a newer Troupe" / "made by an older Troupe").
std::string format_problem(bool stamped, const std::string& name, int64_t version, const CheckpointFormat& expected);

// Throws Error when the archive's stamp is not `expected` (format_problem).
template <class Archive>
void check_format(Archive& archive, const CheckpointFormat& expected) {
  std::string name;
  const bool stamped = try_read_string(archive, kFormatNameKey, name);
  const int64_t version = stamped ? read_int(archive, kFormatVersionKey) : 0;
  const std::string problem = format_problem(stamped, name, version, expected);
  if (!problem.empty()) throw Error(problem);
}

// Every field of `config` as "<prefix><field>", a 0-d tensor.
template <class Archive, class Config>
void write_config(Archive& archive, const std::string& prefix, const Config& config) {
  visit_config_fields(config, [&](const char* name, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<Field>) {
      write_tensor(archive, prefix + name, torch::tensor(static_cast<int64_t>(field)));
    } else if constexpr (std::is_floating_point_v<Field>) {  // torch::tensor(double) would round to float32
      write_tensor(archive, prefix + name, torch::tensor(field, torch::kFloat64));
    } else {
      write_tensor(archive, prefix + name, torch::tensor(field));
    }
  });
}

// The inverse of write_config. A field the archive lacks keeps its default: the file was saved
// before the field existed, and a new field's default is what the code did without it. The
// caller validates the values.
template <class Config, class Archive>
Config read_config(Archive& archive, const std::string& prefix) {
  Config config;
  visit_config_fields(config, [&](const char* name, auto& field) {
    using Field = std::decay_t<decltype(field)>;
    torch::Tensor value;
    if (!try_read_tensor(archive, prefix + name, value)) return;
    if constexpr (std::is_enum_v<Field>) {
      field = static_cast<Field>(value.item<int64_t>());
    } else {
      field = value.item<Field>();
    }
  });
  return config;
}

// Every field as (name, value), in visit order: for config.json and for naming the field in
// which two configs differ. Every field is an integer, a bool, an enum or a double, so a
// double holds each exactly.
template <class Config>
std::vector<std::pair<std::string, double>> config_values(const Config& config) {
  std::vector<std::pair<std::string, double>> values;
  visit_config_fields(config, [&](const char* name, const auto& field) {
    values.emplace_back(name, static_cast<double>(field));
  });
  return values;
}

// "" when a and b are equal field by field, else "<field>: <a> vs <b>" for the first difference.
std::string config_difference(const std::vector<std::pair<std::string, double>>& a,
                              const std::vector<std::pair<std::string, double>>& b);

// Throws Error naming the first differing field when a checkpoint's config is not `current`.
template <class Config>
void require_same_config(const Config& stored, const Config& current, const std::string& what) {
  const std::string difference = config_difference(config_values(stored), config_values(current));
  if (!difference.empty())
    throw Error("the checkpoint was trained with another " + what + " config (" + difference + " now)");
}

// Every field by name for config.json and model.json, each as its own JSON type: integers and
// enums (their integer value) as integers, bools as booleans, doubles as numbers.
template <class Config>
nlohmann::json config_json(const Config& config) {
  nlohmann::json j = nlohmann::json::object();
  visit_config_fields(config, [&](const char* name, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<Field>) {
      j[name] = static_cast<int64_t>(field);
    } else {
      j[name] = field;
    }
  });
  return j;
}

// How many values (parameters and buffers) the weights under `key` hold, read from the file
// before any network is built.
int64_t stored_weight_count(torch::serialize::InputArchive& archive, const std::string& key);
// A config is checked against the file before its network is built: a crafted one (a width of
// a million) would otherwise allocate gigabytes, or be killed for memory, before its weights are
// found missing. `needed` is a lower bound on the config's weight count; throws Error naming
// `what` when the file holds fewer.
void check_weights_present(double needed, int64_t stored, const std::string& what);

// The module's weights (parameters and buffers) as a nested archive under `key`.
void write_weights(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& module);
// Loads them into a module built from the stored config. Archive reads replace tensors
// wholesale, so shapes are compared afterwards: a mismatch throws Error naming `what`.
void read_weights(torch::serialize::InputArchive& archive, const std::string& key, torch::nn::Module& module,
                  const std::string& what);

// Stamps the format, lets `fill` write the rest, and writes `path` atomically.
void save_checkpoint(const std::string& path, const CheckpointFormat& format,
                     const std::function<void(torch::serialize::OutputArchive&)>& fill);

// The most a checkpoint's archive may hold: a paper-size run with its optimizer state is < 1 GB.
constexpr size_t kMaxCheckpointBytes = size_t{16} << 30;

// Opens `path`, checks its format and returns read(archive). Every failure (unreadable file,
// wrong format or version, missing key, bad value) throws Error "<path>: <problem>".
template <class Read>
auto load_checkpoint(const std::string& path, const CheckpointFormat& format, Read&& read) {
  torch::serialize::InputArchive archive;
  try {
    // libtorch's reader trusts the archive: a flipped bit in a TorchScript record crashed it
    // (SIGSEGV in its type parser, found by fuzz_checkpoint), so every member's CRC-32 is
    // checked first.
    check_zip_integrity(path, kMaxCheckpointBytes);
    archive.load_from(path, torch::kCPU);  // whatever device wrote it; trainers move what they load
  } catch (const std::exception&) {  // c10::Error, and what libtorch's readers throw of their own
    fail_file(path, "not a readable checkpoint (missing, truncated or corrupt)");
  }
  try {
    check_format(archive, format);
    return read(archive);
  } catch (const c10::Error& e) {
    fail_file(path, format.name + " checkpoint: " + clip(e.what_without_backtrace()));
  } catch (const Error& e) {
    fail_file(path, e.what());
  } catch (const std::exception& e) {  // a corrupt stream can fail inside libtorch's unpickler
    fail_file(path, format.name + " checkpoint: " + clip(e.what()));
  }
}

}  // namespace troupe::model
