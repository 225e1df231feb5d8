#include "train/ema.h"

#include "core/error.h"

namespace troupe::train {

namespace {
std::vector<torch::Tensor> detached_copies(const std::vector<torch::Tensor>& tensors) {
  std::vector<torch::Tensor> out;
  for (const auto& t : tensors) out.push_back(t.detach().clone());
  return out;
}
}  // namespace

Ema::Ema(const torch::nn::Module& model, double beta)
    : beta_(beta), parameters_(detached_copies(model.parameters())), buffers_(detached_copies(model.buffers())) {}

void Ema::update(const torch::nn::Module& model, double beta) {
  torch::NoGradGuard no_grad;
  const auto current = model.parameters();
  TORCH_CHECK(current.size() == parameters_.size(), "Ema: the model's parameter list changed");
  for (size_t i = 0; i < current.size(); ++i) parameters_[i].lerp_(current[i].detach(), 1.0 - beta);
  const auto buffers = model.buffers();
  for (size_t i = 0; i < buffers.size(); ++i) buffers_[i].copy_(buffers[i]);
}

void Ema::copy_to(torch::nn::Module& model) const {
  torch::NoGradGuard no_grad;
  auto parameters = model.parameters();
  auto buffers = model.buffers();
  TORCH_CHECK(parameters.size() == parameters_.size() && buffers.size() == buffers_.size(),
              "Ema: copy_to needs the same architecture");
  for (size_t i = 0; i < parameters.size(); ++i) parameters[i].copy_(parameters_[i]);
  for (size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(buffers_[i]);
}

void Ema::save(torch::serialize::OutputArchive& archive, const std::string& key) const {
  for (size_t i = 0; i < parameters_.size(); ++i) archive.write(key + ".p" + std::to_string(i), parameters_[i]);
  for (size_t i = 0; i < buffers_.size(); ++i) archive.write(key + ".b" + std::to_string(i), buffers_[i], true);
}

void Ema::load(torch::serialize::InputArchive& archive, const std::string& key) {
  const auto read_all = [&](std::vector<torch::Tensor>& tensors, const std::string& tag) {
    for (size_t i = 0; i < tensors.size(); ++i) {
      const std::string name = key + tag + std::to_string(i);
      torch::Tensor stored;
      archive.read(name, stored);
      if (stored.sizes() != tensors[i].sizes()) throw Error("EMA tensor '" + name + "' does not match the model");
      tensors[i] = stored.to(tensors[i].device());  // checkpoints load on the CPU
    }
  };
  read_all(parameters_, ".p");
  read_all(buffers_, ".b");
}

}  // namespace troupe::train
