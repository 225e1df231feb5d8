#include "model/common/device.h"

#include "core/error.h"

namespace troupe::model {

torch::Device parse_device(const std::string& text) {
  const std::string quoted = "--device '" + text.substr(0, 40) + "'";
  if (text == "cpu") return torch::kCPU;
  if (text != "cuda" && text.rfind("cuda:", 0) != 0) throw Error(quoted + ": expected cpu, cuda or cuda:N");
  if (!torch::cuda::is_available())
    throw Error(quoted + ": this build's libtorch has no CUDA, or no GPU is visible (build against a CUDA libtorch: "
                         "docs/training.md)");
  if (text == "cuda") return {torch::kCUDA};
  const std::string index = text.substr(5);
  if (index.empty() || index.size() > 3 || index.find_first_not_of("0123456789") != std::string::npos)
    throw Error(quoted + ": expected cpu, cuda or cuda:N");
  const int gpu = std::stoi(index);
  const auto count = static_cast<int>(torch::cuda::device_count());
  if (gpu >= count) throw Error(quoted + ": there are " + std::to_string(count) + " GPUs (cuda:0 .. cuda:" + std::to_string(count - 1) + ")");
  return {torch::kCUDA, static_cast<c10::DeviceIndex>(gpu)};
}

torch::Device worker_device(const torch::Device& requested, int local_rank) {
  if (!requested.is_cuda() || requested.has_index()) return requested;
  return {torch::kCUDA, static_cast<c10::DeviceIndex>(local_rank)};
}

}  // namespace troupe::model
