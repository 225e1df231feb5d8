#include "diffusion/trajectory_diffusion.h"

#include "core/error.h"
#include "model/common/batch_shard.h"
#include "motion/representation.h"

namespace troupe::diffusion {
using torch::indexing::Slice;

TrajectoryDiffusion::TrajectoryDiffusion(tcdiff::Denoiser denoiser, motion::Normalizer normalizer, Precision precision)
    : denoiser_(std::move(denoiser)),
      fast_denoiser_(precision == Precision::kFp32 ? nullptr : denoiser_in(denoiser_, precision)),
      normalizer_(std::move(normalizer)),
      schedule_(NoiseSchedule::cosine(denoiser_->config().diffusion_steps)) {}

torch::Tensor TrajectoryDiffusion::with_trajectory(const torch::Tensor& x, const torch::Tensor& trajectory) const {
  if (denoiser_->config().one_stage_baseline) return x;
  auto out = x.clone();
  out.index_put_({"...", Slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd)}, trajectory);
  return out;
}

torch::Tensor TrajectoryDiffusion::q_sample(const torch::Tensor& x0, const torch::Tensor& t,
                                            const torch::Tensor& noise) const {
  const auto abar = schedule_.abar(t).to(x0.options()).view({-1, 1, 1, 1});
  const auto x_t = abar.sqrt() * x0 + (1 - abar).sqrt() * noise;
  return with_trajectory(x_t, x0.index({"...", Slice(motion::kTrajectoryBegin, motion::kTrajectoryEnd)}));
}

MotionLosses TrajectoryDiffusion::training_losses(const torch::Tensor& x0, const torch::Tensor& music,
                                                  const torch::Tensor& present) {
  const auto& config = denoiser_->config();
  // Each sample's draws are its own in the global batch, whatever the process count.
  const auto shard = model::current_shard(x0.size(0));
  const auto t = shard.randint(schedule_.steps(), {}, torch::TensorOptions().dtype(torch::kLong).device(x0.device()));
  const auto x_t = q_sample(x0, t, shard.randn(x0.sizes().slice(1).vec(), x0.options()));
  const auto keep_music = shard.rand({}, x0.options()) >= config.music_drop_prob;
  const auto predicted = denoiser_(x_t, music, t, keep_music, present);
  return motion_losses(predicted, x0, normalizer_, config, present);
}

tcdiff::EncodedMusic TrajectoryDiffusion::encode_for_guidance(tcdiff::Denoiser& denoiser, const torch::Tensor& music) {
  const int64_t B = music.size(0);
  const auto bool_options = torch::TensorOptions().dtype(torch::kBool).device(music.device());
  const auto keep = torch::cat({torch::ones({B}, bool_options), torch::zeros({B}, bool_options)});
  const auto dtype = denoiser->parameters().front().scalar_type();
  auto encoded = denoiser->encode_music(torch::cat({music, music}).to(dtype), keep);
  denoiser->cache_music_keys_values(encoded);  // every step reuses them
  return encoded;
}

torch::Tensor TrajectoryDiffusion::guided_x0(tcdiff::Denoiser& denoiser, const torch::Tensor& x_t,
                                             const tcdiff::EncodedMusic& guidance_music, int64_t t, double weight,
                                             const torch::Tensor& present) {
  const int64_t B = x_t.size(0);
  const auto times = torch::full({2 * B}, t, torch::TensorOptions().dtype(torch::kLong).device(x_t.device()));
  // Both branches share x_t: the denoiser runs what comes before the music once (denoiser.h).
  const auto both = denoiser->denoise(x_t, guidance_music, times, present).to(x_t.scalar_type());
  const auto conditional = both.narrow(0, 0, B), unconditional = both.narrow(0, B, B);
  return unconditional + weight * (conditional - unconditional);
}

torch::Tensor TrajectoryDiffusion::with_known(const torch::Tensor& x, const Inpainting& known, int64_t t) const {
  if (known.empty() || t < 0) return x;  // the final x0 is the model's own: callers blend it in
  const auto& values = known.values;
  const auto at_level =
      q_sample(values, torch::full({values.size(0)}, t, torch::dtype(torch::kLong).device(values.device())),
               torch::randn_like(values));
  if (known.mask.defined()) return torch::where(known.mask, at_level, x);
  auto out = x.clone();
  out.narrow(2, 0, values.size(2)).copy_(at_level);
  return out;
}

torch::Tensor TrajectoryDiffusion::sample(const torch::Tensor& music, const torch::Tensor& trajectory,
                                          const DdimOptions& options, double guidance_weight, const Inpainting& known,
                                          const torch::Tensor& present) {
  torch::NoGradGuard no_grad;
  const auto shape = std::vector<int64_t>{trajectory.size(0), trajectory.size(1), trajectory.size(2),
                                          denoiser_->config().frame_dim};
  const auto& values = known.values;
  const int64_t known_frames = known.mask.defined() ? shape[2] : values.defined() ? values.size(2) : 0;
  if (values.defined() && (values.dim() != 4 || values.size(0) != shape[0] || values.size(1) != shape[1] ||
                           values.size(2) > shape[2] || values.size(2) != known_frames || values.size(3) != shape[3])) {
    throw Error("known frames for inpainting must be (batch, dancers, <= window, frame_dim) like the sample, and "
                "the whole window with a mask");
  }
  // The same music for every step; with a bf16 copy, encoded by it too for all steps but the last.
  const auto guidance_music = encode_for_guidance(music);
  const int64_t last_t = ddim_time_pairs(schedule_.steps(), options.steps).back().first;
  const auto fast_music = fast_denoiser_ ? encode_for_guidance(fast_denoiser_, music) : tcdiff::EncodedMusic{};
  const auto predict = [&](const torch::Tensor& x_t, int64_t t) {
    if (fast_denoiser_ && t != last_t) return guided_x0(fast_denoiser_, x_t, fast_music, t, guidance_weight, present);
    return guided_x0(x_t, guidance_music, t, guidance_weight, present);
  };
  // The trajectory is the condition: written into x_T and back after every step, so the
  // sample's root path is exactly the one asked for.
  const auto constrain = [&](const torch::Tensor& x, int64_t t) {
    return with_trajectory(with_known(x, known, t), trajectory);
  };
  return ddim_sample(schedule_, predict, shape, options, constrain, trajectory.options());
}

}  // namespace troupe::diffusion
