#include "train/adan.h"

#include <ATen/Parallel.h>

#include <cmath>

#include "core/error.h"

namespace troupe::train {

namespace {

// The per-step constants of the update below.
struct AdanStep {
  float b1, b2, b3, eps, lr, decay;  // decay = 1 / (1 + weight_decay * lr)
  float cm, cv, cn;                  // bias corrections of m, v, n
};

bool fusable(const std::vector<torch::Tensor>& tensors) {
  for (const auto& t : tensors) {
    if (!t.device().is_cpu() || t.scalar_type() != torch::kFloat || !t.is_contiguous()) return false;
  }
  return true;
}

// The update of step() in one pass over the elements, for CPU float tensors: libtorch's
// operations make about twenty passes over each parameter-sized tensor, most with a temporary.
void fused_update(const AdanStep& k, torch::Tensor& p, const torch::Tensor& g, torch::Tensor& m, torch::Tensor& v,
                  torch::Tensor& n, torch::Tensor& previous_grad) {
  float *pp = p.data_ptr<float>(), *pm = m.data_ptr<float>(), *pv = v.data_ptr<float>(), *pn = n.data_ptr<float>(),
        *pprev = previous_grad.data_ptr<float>();
  const float* pg = g.data_ptr<float>();
  at::parallel_for(0, p.numel(), 1 << 14, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const float grad = pg[i], d = grad - pprev[i];
      const float m_i = pm[i] * (1 - k.b1) + k.b1 * grad;
      const float v_i = pv[i] * (1 - k.b2) + k.b2 * d;
      const float step = grad + (1 - k.b2) * d;
      const float n_i = pn[i] * (1 - k.b3) + k.b3 * (step * step);
      const float update = (m_i * k.cm + (1 - k.b2) * k.cv * v_i) / (std::sqrt(n_i * k.cn) + k.eps);
      pp[i] = (pp[i] - k.lr * update) * k.decay;
      pm[i] = m_i;
      pv[i] = v_i;
      pn[i] = n_i;
      pprev[i] = grad;
    }
  });
}

}  // namespace

Adan::Adan(std::vector<torch::Tensor> parameters, AdanOptions options)
    : parameters_(std::move(parameters)), states_(parameters_.size()), options_(options) {}

void Adan::step() {
  torch::NoGradGuard no_grad;
  ++step_;
  const auto& o = options_;
  const auto correction = [&](double b) { return 1.0 / (1.0 - std::pow(1.0 - b, static_cast<double>(step_))); };
  const double cm = correction(o.b1), cv = correction(o.b2), cn = correction(o.b3);
  const AdanStep fused{static_cast<float>(o.b1), static_cast<float>(o.b2), static_cast<float>(o.b3),
                       static_cast<float>(o.eps), static_cast<float>(o.lr),
                       static_cast<float>(1.0 / (1.0 + o.weight_decay * o.lr)), static_cast<float>(cm),
                       static_cast<float>(cv), static_cast<float>(cn)};
  for (size_t i = 0; i < parameters_.size(); ++i) {
    auto& p = parameters_[i];
    if (!p.grad().defined()) continue;
    const auto g = p.grad();
    auto& s = states_[i];
    if (!s.m.defined()) {  // first update of this parameter: no gradient difference yet
      s.m = torch::zeros_like(p);
      s.v = torch::zeros_like(p);
      s.n = torch::zeros_like(p);
      s.previous_grad = g.clone();
    }
    if (fusable({p, g, s.m, s.v, s.n, s.previous_grad})) {
      fused_update(fused, p, g, s.m, s.v, s.n, s.previous_grad);
      continue;
    }
    // Any other device or layout: the same update in libtorch operations.
    const auto d = g - s.previous_grad;
    s.m.mul_(1 - o.b1).add_(g, o.b1);
    s.v.mul_(1 - o.b2).add_(d, o.b2);
    s.n.mul_(1 - o.b3).add_((g + (1 - o.b2) * d).square(), o.b3);
    const auto update = (s.m * cm + (1 - o.b2) * cv * s.v) / ((s.n * cn).sqrt() + o.eps);
    p.sub_(update, o.lr).div_(1 + o.weight_decay * o.lr);
    s.previous_grad.copy_(g);
  }
}

void Adan::zero_grad() {
  for (auto& p : parameters_)
    if (p.grad().defined()) p.mutable_grad().zero_();
}

void Adan::save(torch::serialize::OutputArchive& archive, const std::string& key) const {
  archive.write(key + ".step", torch::tensor(step_, torch::kLong));
  for (size_t i = 0; i < states_.size(); ++i) {
    const auto& s = states_[i];
    if (!s.m.defined()) continue;
    const std::string prefix = key + "." + std::to_string(i) + ".";
    archive.write(prefix + "m", s.m);
    archive.write(prefix + "v", s.v);
    archive.write(prefix + "n", s.n);
    archive.write(prefix + "previous_grad", s.previous_grad);
  }
}

void Adan::load(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor step;
  archive.read(key + ".step", step);
  step_ = step.item<int64_t>();
  for (size_t i = 0; i < states_.size(); ++i) {
    const std::string prefix = key + "." + std::to_string(i) + ".";
    State s;
    if (!archive.try_read(prefix + "m", s.m)) continue;  // never updated before the save
    archive.read(prefix + "v", s.v);
    archive.read(prefix + "n", s.n);
    archive.read(prefix + "previous_grad", s.previous_grad);
    if (s.m.sizes() != parameters_[i].sizes())
      throw Error("optimizer state '" + prefix + "m' does not match its parameter's shape");
    const auto on_parameter = [&](const torch::Tensor& t) { return t.to(parameters_[i].device()); };
    states_[i] = {on_parameter(s.m), on_parameter(s.v), on_parameter(s.n), on_parameter(s.previous_grad)};
  }
}

}  // namespace troupe::train
