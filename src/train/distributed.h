#pragma once
// Data-parallel training on PyTorch's c10d: every process holds the whole model, trains on its
// shard of each global batch (model/common/batch_shard.h) and averages the gradients with the
// others before the optimizer step, so all processes keep identical weights. The collectives are
// c10d's: ProcessGroupGloo on CPUs (TCPStore rendezvous over TCP, loopback on one machine) and
// ProcessGroupNCCL on CUDA GPUs where libtorch has it.
//
// Processes find each other through the environment, torchrun's convention: RANK, WORLD_SIZE,
// LOCAL_RANK, MASTER_ADDR, MASTER_PORT. `troupe train ... --nproc N` sets them for N local
// workers (train/launcher.h); torchrun, Slurm's srun (with those variables exported) or a shell
// per machine set them for several machines.
#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace troupe::train {

struct WorldConfig {
  int rank = 0, world_size = 1, local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::string backend = "gloo";  // "gloo" or "nccl"
  std::chrono::seconds timeout{60};  // a collective or the rendezvous waiting longer fails

  // From RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR and MASTER_PORT; one process when
  // WORLD_SIZE is unset. Throws Error naming a malformed variable.
  static WorldConfig from_environment();
};

// Whether this build can run several processes (libtorch's c10d with Gloo was found).
bool distributed_available();

class Collectives;  // the c10d process group behind a World

// The processes of one run. A world of one process needs no c10d and does nothing.
class World {
 public:
  World();  // one process
  // Joins the others (the rendezvous waits up to config.timeout). Throws Error when this build
  // has no c10d or the rendezvous fails.
  explicit World(const WorldConfig& config);
  ~World();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool writes() const { return rank_ == 0; }  // rank 0 alone writes logs, validation and checkpoints

  // Element-wise mean over the processes, in place.
  void average(torch::Tensor& tensor) const;
  // Rank 0's values into every process's tensors (all of one dtype and device), in place.
  void broadcast(const std::vector<torch::Tensor>& tensors) const;
  const Collectives* collectives() const { return collectives_.get(); }

 private:
  int rank_ = 0, size_ = 1;
  std::unique_ptr<Collectives> collectives_;
};

// Averages the gradients of `parameters` over the world's processes. Gradients are copied into
// buckets of about bucket_bytes as the backward pass produces them (a hook per parameter), and
// a bucket's all-reduce starts as soon as it is full, in bucket order, while the backward pass
// goes on; finish() waits for the rest and writes the means back into the gradients.
class GradientSync {
 public:
  GradientSync(const World& world, std::vector<torch::Tensor> parameters, int64_t bucket_bytes = 25 << 20);
  ~GradientSync();
  GradientSync(const GradientSync&) = delete;
  GradientSync& operator=(const GradientSync&) = delete;

  // After backward(): every parameter's gradient is the mean over the processes. A parameter
  // that had no gradient in this step keeps none.
  void finish();
  int64_t buckets() const;

 private:
  struct Bucket;
  void gradient_ready(size_t parameter, const torch::Tensor& gradient);
  void launch_ready_buckets();

  const World& world_;
  std::vector<torch::Tensor> parameters_;
  std::vector<unsigned> hooks_;
  std::vector<Bucket> buckets_;
  struct Slot {
    size_t bucket, position;  // which bucket, and the parameter's place in its list
    int64_t first;            // its first element in the bucket's flat tensor
  };
  std::vector<Slot> slot_of_;  // per parameter
  size_t next_launch_ = 0;
};

}  // namespace troupe::train
