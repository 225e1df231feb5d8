#include "diffusion/precision.h"

#include <ATen/CPUGeneratorImpl.h>

#include "core/error.h"

namespace troupe::diffusion {

Precision parse_precision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  throw Error("unknown precision '" + name + "' (choose fp32 or bf16)");
}

std::string precision_name(Precision precision) { return precision == Precision::kBf16 ? "bf16" : "fp32"; }

namespace {
// Module::to(dtype) would also cast integer buffers, so each tensor is cast on its own.
void copy_cast(const torch::OrderedDict<std::string, torch::Tensor>& from,
               torch::OrderedDict<std::string, torch::Tensor>& to, torch::Dtype dtype) {
  for (auto& item : to) {
    const auto& source = from[item.key()];
    item.value().set_data(source.is_floating_point() ? source.to(dtype) : source.clone());
  }
}

// A denoiser of this config whose construction leaves the global random stream where it was.
// Building a module draws its initial weights from that stream, after generate_dance seeded it;
// the copy's weights are overwritten at once, so the draw is undone: otherwise a bf16 sample
// would see other noise than the fp32 sample of the same seed and land as far from it as
// another seed's dance does.
tcdiff::Denoiser blank_denoiser(const tcdiff::TcdiffConfig& config) {
  auto generator = at::detail::getDefaultCPUGenerator();
  const auto state = generator.get_state();
  tcdiff::Denoiser blank(config);
  generator.set_state(state);
  return blank;
}
}  // namespace

tcdiff::Denoiser denoiser_in(const tcdiff::Denoiser& model, Precision precision) {
  if (precision == Precision::kFp32) return model;
  torch::NoGradGuard no_grad;
  auto copy = blank_denoiser(model->config());
  auto parameters = copy->named_parameters(), buffers = copy->named_buffers();
  copy_cast(model->named_parameters(), parameters, torch::kBFloat16);
  copy_cast(model->named_buffers(), buffers, torch::kBFloat16);
  copy->eval();
  return copy;
}

}  // namespace troupe::diffusion
