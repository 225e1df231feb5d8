#pragma once
// `--device cpu|cuda|cuda:N`: where the networks run. The CPU runs the fast kernels
// (model/common/ops.h); CUDA runs the plain-libtorch references, in a build against a CUDA
// libtorch (docs/training.md: CUDA is untested so far).
#include <torch/torch.h>

#include <string>

namespace troupe::model {

// Throws Error for another name, for cuda in a build or on a machine without CUDA, and for a
// GPU index that is not there.
torch::Device parse_device(const std::string& text);

// The device of a data-parallel worker: `requested`, or for plain "cuda" the GPU of its local
// rank (cuda:LOCAL_RANK), so the processes of one machine take one GPU each.
torch::Device worker_device(const torch::Device& requested, int local_rank);

}  // namespace troupe::model
