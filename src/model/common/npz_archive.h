#pragma once
// The .npz container of model/common/checkpoint.h: a model folder's network files. A model
// folder is shared like a dataset, so its files are untrusted input. As .npz they are read by
// Troupe's own bounded reader (core/npz.h: sizes checked against headers before anything is
// inflated, every CRC checked), never by libtorch's TorchScript loader, and np.load opens them.
//
// Members, by key: a 0-d array for each tensor, integer and config field written, a 0-d string
// for each string, and "<key>.<name>" for each parameter and buffer of a module written under
// `key` (float32 weights as '<f4', integer buffers as '<i8').
#include <torch/torch.h>

#include <string>
#include <utility>

#include "core/npz.h"
#include "model/common/checkpoint.h"

namespace troupe::model {

struct NpzArchiveWriter {
  NpzWriter npz;
};

struct NpzArchiveReader {
  Npz npz;
};

void write_tensor(NpzArchiveWriter& archive, const std::string& key, const torch::Tensor& value);
void write_string(NpzArchiveWriter& archive, const std::string& key, const std::string& value);
void write_int(NpzArchiveWriter& archive, const std::string& key, int64_t value);
void write_weights(NpzArchiveWriter& archive, const std::string& key, const torch::nn::Module& module);

// As the torch::serialize overloads: false when the key is absent, Error when it holds
// something else (a string where a number belongs, a dtype Troupe never writes).
bool try_read_tensor(NpzArchiveReader& archive, const std::string& key, torch::Tensor& value);
bool try_read_string(NpzArchiveReader& archive, const std::string& key, std::string& value);
bool try_read_int(NpzArchiveReader& archive, const std::string& key, int64_t& value);
// The values of every member under `key`, for the weight budget (check_weights_present).
int64_t stored_weight_count(NpzArchiveReader& archive, const std::string& key);
// Copies each of the module's parameters and buffers from "<key>.<name>". Throws Error naming
// `what` and the weight when one is missing, has another shape or dtype, or when a member under
// `key` names no weight of the module.
void read_weights(NpzArchiveReader& archive, const std::string& key, torch::nn::Module& module,
                  const std::string& what);

// Stamps the format, lets `fill` write the rest, and writes `path` atomically.
void save_npz_archive(const std::string& path, const CheckpointFormat& format,
                      const std::function<void(NpzArchiveWriter&)>& fill);

// Reads `path` (at most kNpzMaxBytes of array data), checks its format and returns
// read(archive). Every failure throws Error "<path>: <problem>".
template <class Read>
auto load_npz_archive(const std::string& path, const CheckpointFormat& format, Read&& read) {
  NpzArchiveReader archive{read_npz(path)};
  try {
    check_format(archive, format);
    return read(archive);
  } catch (const c10::Error& e) {  // a value torch refuses, e.g. a config field of several elements
    fail_file(path, format.name + " file: " + clip(e.what_without_backtrace()));
  } catch (const Error& e) {
    fail_file(path, e.what());
  }
}

}  // namespace troupe::model
