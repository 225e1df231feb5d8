#include "train/distributed.h"

#include <cstdlib>

#include "core/error.h"

#ifdef TROUPE_WITH_GLOO
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif
#ifdef TROUPE_WITH_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

namespace troupe::train {

// The collectives the training loop needs, over one c10d process group.
class Collectives {
 public:
  virtual ~Collectives() = default;
  // Starts a sum over the processes of each tensor, in place; wait() ends it.
  class Pending {
   public:
    virtual ~Pending() = default;
    virtual void wait() = 0;
  };
  virtual std::unique_ptr<Pending> all_reduce_sum(std::vector<torch::Tensor>& tensors) const = 0;
  virtual void broadcast_from_rank0(std::vector<torch::Tensor>& tensors) const = 0;
};

namespace {

int int_variable(const char* name, int fallback, int lowest) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < lowest || value > 1 << 20)
    throw Error(std::string("environment variable ") + name + "='" + std::string(text).substr(0, 40) +
                "' is not an integer of at least " + std::to_string(lowest));
  return static_cast<int>(value);
}

#ifdef TROUPE_WITH_GLOO
// Any c10d group: ProcessGroupGloo and ProcessGroupNCCL offer the same calls.
template <class Group>
class C10dCollectives : public Collectives {
 public:
  explicit C10dCollectives(c10::intrusive_ptr<Group> group) : group_(std::move(group)) {}

  std::unique_ptr<Pending> all_reduce_sum(std::vector<torch::Tensor>& tensors) const override {
    return std::make_unique<Work>(group_->allreduce(tensors));
  }
  void broadcast_from_rank0(std::vector<torch::Tensor>& tensors) const override {
    group_->broadcast(tensors)->wait();
  }

 private:
  template <class Handle>
  struct WorkOf : Pending {
    explicit WorkOf(Handle handle) : handle(std::move(handle)) {}
    void wait() override { handle->wait(); }
    Handle handle;
  };
  using Work = WorkOf<decltype(std::declval<Group&>().allreduce(std::declval<std::vector<at::Tensor>&>()))>;
  c10::intrusive_ptr<Group> group_;
};

std::unique_ptr<Collectives> connect(const WorldConfig& config) {
  c10d::TCPStoreOptions store_options;
  store_options.port = static_cast<uint16_t>(config.master_port);
  store_options.isServer = config.rank == 0;
  store_options.numWorkers = config.world_size;
  store_options.timeout = config.timeout;
  auto store = c10::make_intrusive<c10d::TCPStore>(config.master_addr, store_options);
  if (config.backend == "nccl") {
#ifdef TROUPE_WITH_NCCL
    auto options = c10d::ProcessGroupNCCL::Options::create();
    options->timeout = config.timeout;
    return std::make_unique<C10dCollectives<c10d::ProcessGroupNCCL>>(
        c10::make_intrusive<c10d::ProcessGroupNCCL>(store, config.rank, config.world_size, options));
#endif
  }
  auto options = c10d::ProcessGroupGloo::Options::create(config.timeout);
  options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(config.master_addr));
  options->threads = 2;
  return std::make_unique<C10dCollectives<c10d::ProcessGroupGloo>>(
      c10::make_intrusive<c10d::ProcessGroupGloo>(store, config.rank, config.world_size, options));
}
#endif

// Runs a c10d call, turning its errors (a peer gone, a timeout) into one line naming this rank.
template <class Call>
auto collective(int rank, const char* what, Call call) {
  try {
    return call();
  } catch (const c10::Error& e) {
    throw Error("rank " + std::to_string(rank) + ": " + what + " with the other processes failed: " +
                e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw Error("rank " + std::to_string(rank) + ": " + what + " with the other processes failed: " + e.what());
  }
}

}  // namespace

WorldConfig WorldConfig::from_environment() {
  WorldConfig config;
  config.world_size = int_variable("WORLD_SIZE", 1, 1);
  config.rank = int_variable("RANK", 0, 0);
  config.local_rank = int_variable("LOCAL_RANK", config.rank, 0);
  if (config.rank >= config.world_size)
    throw Error("environment: RANK=" + std::to_string(config.rank) + " is not below WORLD_SIZE=" +
                std::to_string(config.world_size));
  if (const char* addr = std::getenv("MASTER_ADDR"); addr != nullptr && *addr != '\0') config.master_addr = addr;
  config.master_port = int_variable("MASTER_PORT", config.master_port, 1);
  if (config.master_port > 65535) throw Error("environment: MASTER_PORT=" + std::to_string(config.master_port) + " is not a port");
  return config;
}

bool distributed_available() {
#ifdef TROUPE_WITH_GLOO
  return true;
#else
  return false;
#endif
}

World::World() = default;

World::World(const WorldConfig& config) : rank_(config.rank), size_(config.world_size) {
  if (size_ == 1) return;
#ifndef TROUPE_WITH_NCCL
  if (config.backend == "nccl")
    throw Error("--backend nccl: this build's libtorch has no NCCL (use gloo, or build against a CUDA libtorch)");
#endif
#ifdef TROUPE_WITH_GLOO
  const std::string joining = "joining at " + config.master_addr + ":" + std::to_string(config.master_port);
  collectives_ = collective(rank_, joining.c_str(), [&] { return connect(config); });
#else
  throw Error("this build of Troupe has no c10d Gloo (libtorch's distributed package and libgloo-dev): it "
              "trains in one process only");
#endif
}

World::~World() = default;

// c10d's collectives take a list of one tensor per device of the process: one tensor here.
void World::average(torch::Tensor& tensor) const {
  if (size_ == 1) return;
  std::vector<torch::Tensor> one{tensor};
  collective(rank_, "averaging", [&] { collectives_->all_reduce_sum(one)->wait(); });
  tensor.div_(size_);
}

void World::broadcast(const std::vector<torch::Tensor>& tensors) const {
  if (size_ == 1) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> flat;
  for (const auto& t : tensors) flat.push_back(t.detach().reshape(-1));
  std::vector<torch::Tensor> one{torch::cat(flat)};
  collective(rank_, "broadcasting", [&] { collectives_->broadcast_from_rank0(one); });
  int64_t offset = 0;
  for (const auto& t : tensors) {
    t.detach().copy_(one[0].narrow(0, offset, t.numel()).view_as(t));
    offset += t.numel();
  }
}

struct GradientSync::Bucket {
  torch::Tensor flat;                    // the bucket's gradients side by side
  std::vector<size_t> parameters;        // which parameters it holds
  size_t waiting = 0;                    // gradients still to arrive in this step
  std::vector<bool> arrived;             // per parameter of the bucket, in this step
  std::unique_ptr<Collectives::Pending> reduction;
};

GradientSync::GradientSync(const World& world, std::vector<torch::Tensor> parameters, int64_t bucket_bytes)
    : world_(world), parameters_(std::move(parameters)), slot_of_(parameters_.size()) {
  if (world_.size() == 1) return;
  // The backward pass produces the last layers' gradients first: buckets fill from the end.
  int64_t bytes = 0;
  for (size_t i = parameters_.size(); i-- > 0;) {
    const auto& p = parameters_[i];
    if (buckets_.empty() || bytes >= bucket_bytes) {
      buckets_.emplace_back();
      bytes = 0;
    }
    auto& bucket = buckets_.back();
    slot_of_[i] = {buckets_.size() - 1, bucket.parameters.size(), bytes / static_cast<int64_t>(p.element_size())};
    bucket.parameters.push_back(i);
    bytes += p.numel() * static_cast<int64_t>(p.element_size());
  }
  for (size_t b = 0; b < buckets_.size(); ++b) {
    auto& bucket = buckets_[b];
    int64_t elements = 0;
    for (const size_t i : bucket.parameters) elements += parameters_[i].numel();
    bucket.flat = torch::zeros({elements}, parameters_[bucket.parameters.front()].options().requires_grad(false));
    bucket.waiting = bucket.parameters.size();
    bucket.arrived.assign(bucket.parameters.size(), false);
  }
  for (size_t i = 0; i < parameters_.size(); ++i)
    hooks_.push_back(parameters_[i].register_hook([this, i](const torch::Tensor& g) { gradient_ready(i, g); }));
}

int64_t GradientSync::buckets() const { return static_cast<int64_t>(buckets_.size()); }

GradientSync::~GradientSync() {
  for (size_t i = 0; i < hooks_.size(); ++i) parameters_[i].remove_hook(hooks_[i]);
}

void GradientSync::gradient_ready(size_t parameter, const torch::Tensor& gradient) {
  const Slot& slot = slot_of_[parameter];
  auto& bucket = buckets_[slot.bucket];
  if (bucket.arrived[slot.position]) return;  // a parameter's leaf hook fires once per backward pass
  bucket.arrived[slot.position] = true;
  bucket.flat.narrow(0, slot.first, gradient.numel()).copy_(gradient.reshape(-1));
  if (--bucket.waiting == 0) launch_ready_buckets();
}

// Every process must start its reductions in the same order: bucket by bucket.
void GradientSync::launch_ready_buckets() {
  while (next_launch_ < buckets_.size() && buckets_[next_launch_].waiting == 0) {
    std::vector<torch::Tensor> flat{buckets_[next_launch_].flat};
    buckets_[next_launch_].reduction =
        collective(world_.rank(), "averaging gradients", [&] { return world_.collectives()->all_reduce_sum(flat); });
    ++next_launch_;
  }
}

void GradientSync::finish() {
  if (world_.size() == 1) return;
  // Parameters without a gradient in this step (an unused branch) take part as zeros.
  for (auto& bucket : buckets_) {
    for (size_t j = 0; j < bucket.parameters.size(); ++j) {
      if (bucket.arrived[j]) continue;
      const size_t i = bucket.parameters[j];
      bucket.flat.narrow(0, slot_of_[i].first, parameters_[i].numel()).zero_();
      --bucket.waiting;
    }
  }
  launch_ready_buckets();
  for (auto& bucket : buckets_) {
    collective(world_.rank(), "averaging gradients", [&] { bucket.reduction->wait(); });
    bucket.flat.div_(world_.size());
    for (size_t j = 0; j < bucket.parameters.size(); ++j) {
      auto& p = parameters_[bucket.parameters[j]];
      if (bucket.arrived[j] && p.grad().defined())
        p.mutable_grad().copy_(bucket.flat.narrow(0, slot_of_[bucket.parameters[j]].first, p.numel()).view_as(p));
    }
    bucket.reduction.reset();
    bucket.waiting = bucket.parameters.size();
    bucket.arrived.assign(bucket.parameters.size(), false);
  }
  next_launch_ = 0;
}

}  // namespace troupe::train
