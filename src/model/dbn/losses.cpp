#include "model/dbn/losses.h"

#include <sstream>

#include "core/error.h"
#include "model/dancer_mask.h"

namespace troupe::dbn {
namespace {

// Frame-to-frame displacement along time: (B, C, T, 2) -> (B, C, T-1, 2).
torch::Tensor displacement(const torch::Tensor& x) {
  return torch::diff(x, 1, 2);
}

}  // namespace

torch::Tensor reconstruction_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                                  const torch::Tensor& present) {
  return model::present_mse(prediction, target, present);
}

torch::Tensor velocity_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                            const torch::Tensor& present) {
  if (prediction.size(2) < 2) return prediction.sum() * 0;  // one frame has no velocity
  return model::present_mse(displacement(prediction), displacement(target), present);
}

namespace {

// kAdjacent over the pairs (d, d+1) of two real dancers.
torch::Tensor masked_adjacent_distcon(const torch::Tensor& error, const torch::Tensor& present) {
  const auto dancers = error.size(1);
  const auto both_real = present.narrow(1, 1, dancers - 1).logical_and(present.narrow(1, 0, dancers - 1));  // (B, C-1)
  if (!both_real.any().item<bool>()) return error.sum() * 0;
  const auto spacing_error = error.narrow(1, 1, dancers - 1) - error.narrow(1, 0, dancers - 1);
  return model::present_mean(spacing_error.pow(2), both_real);
}

// kAll over each sample's P real dancers: sum_{i<j} ||e_i - e_j||^2 = P sum_i ||e_i - ē||^2
// with ē their mean error, divided by that sample's P - 1 (P = 1: no pairs, 0).
torch::Tensor masked_all_pairs_distcon(const torch::Tensor& error, const torch::Tensor& present) {
  const auto mask = model::dancer_dims(present, error.dim());               // (B, C, 1, 1)
  const auto real = mask.sum(1, /*keepdim=*/true).to(error.dtype());        // (B, 1, 1, 1)
  const auto real_error = torch::where(mask, error, torch::zeros_like(error));
  const auto centred = torch::where(mask, error - real_error.sum(1, /*keepdim=*/true) / real, torch::zeros_like(error));
  const auto per_sample = real.view({-1, 1}) * centred.pow(2).sum({1, 3}) / (real.view({-1, 1}) - 1).clamp_min(1);
  return per_sample.mean();  // (B, T) -> mean
}

}  // namespace

torch::Tensor distance_consistency_loss(const torch::Tensor& prediction, const torch::Tensor& target,
                                        DistConPairs pairs, const torch::Tensor& present) {
  const auto dancers = prediction.size(1);
  if (dancers < 2) return prediction.sum() * 0;  // no pairs
  const auto error = prediction - target;        // (B, C, T, 2)
  if (!model::everyone_present(present)) {
    return pairs == DistConPairs::kAdjacent ? masked_adjacent_distcon(error, present)
                                            : masked_all_pairs_distcon(error, present);
  }
  if (pairs == DistConPairs::kAdjacent) {
    const auto spacing_error = error.narrow(1, 1, dancers - 1) - error.narrow(1, 0, dancers - 1);
    return spacing_error.pow(2).mean();
  }
  // The pair differences (p^i - p^j) - (p̂^i - p̂^j) are differences of the per-dancer errors,
  // and sum_{i<j} ||e_i - e_j||^2 = C sum_i ||e_i - ē||^2, which is O(C) instead of O(C^2).
  const auto centred = error - error.mean(1, /*keepdim=*/true);
  const auto pair_sum = dancers * centred.pow(2).sum({1, 3});  // (B, T)
  return pair_sum.mean() / static_cast<double>(dancers - 1);
}

std::vector<std::pair<std::string, double>> DbnLoss::terms() const {
  return {{"loss", total.item<double>()},
          {"recon", recon.item<double>()},
          {"vel", velocity.item<double>()},
          {"distcon", distcon.item<double>()}};
}

DbnLoss dbn_loss(const torch::Tensor& prediction, const torch::Tensor& target, const DbnConfig& config,
                 const torch::Tensor& present) {
  DbnLoss loss;
  loss.recon = reconstruction_loss(prediction, target, present);
  loss.velocity = velocity_loss(prediction, target, present);
  loss.distcon = distance_consistency_loss(prediction, target, config.distcon_pairs, present);
  loss.total = loss.recon + config.lambda_velocity * loss.velocity + config.lambda_distcon * loss.distcon;
  return loss;
}

DbnWindow window_at(const torch::Tensor& trajectories, const torch::Tensor& music, int64_t start, const DbnConfig& c,
                    const torch::Tensor& present) {
  const auto end = start + c.window + c.step;
  if (trajectories.dim() != 4 || music.dim() != 3 || start < 0 || end > trajectories.size(2) || end > music.size(1)) {
    std::ostringstream problem;
    problem << "DBN window [" << start << ", " << end << ") does not fit clips of trajectories " << trajectories.sizes()
            << " and music " << music.sizes();
    throw Error(problem.str());
  }
  return {trajectories.narrow(2, start, c.window), music.narrow(1, start, c.window + c.step),
          trajectories.narrow(2, start + c.step, c.window), present};
}

DbnLoss dbn_loss(DanceBeatNavigator& model, const DbnWindow& window) {
  return dbn_loss(model->forward(window.trajectories, window.music, window.present), window.targets, model->config(),
                  window.present);
}

}  // namespace troupe::dbn
