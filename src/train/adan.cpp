#include "train/adan.h"

#include <cmath>

#include "core/error.h"

namespace troupe::train {

Adan::Adan(std::vector<torch::Tensor> parameters, AdanOptions options)
    : parameters_(std::move(parameters)), states_(parameters_.size()), options_(options) {}

void Adan::step() {
  torch::NoGradGuard no_grad;
  ++step_;
  const auto& o = options_;
  const auto correction = [&](double b) { return 1.0 / (1.0 - std::pow(1.0 - b, static_cast<double>(step_))); };
  const double cm = correction(o.b1), cv = correction(o.b2), cn = correction(o.b3);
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
    states_[i] = s;
  }
}

}  // namespace troupe::train
