#pragma once
// Beat alignment between a dancer's motion and the music, in the two incompatible conventions of
// metrics.md §3.3. Motions are joint positions (T, J, 3) in metres (any up axis: only speeds are
// used); music beats are times in seconds (Troupe's beat tracker), turned into frame indices.
#include <torch/torch.h>

#include <vector>

namespace troupe::eval {

// Music beat times (s) -> frame indices at `fps`, rounded to the nearest frame (the reference
// scripts hold beats as one-hot frame columns), keeping only indices < num_frames (the column
// is truncated to the motion's length).
std::vector<int64_t> beat_frames(const std::vector<double>& beat_times, double fps, int64_t num_frames);

// Strict local minima of a 1-D signal: x[t] < x[t±k] for k = 1..order with indices clipped at the
// ends, so the first and last samples never qualify (scipy argrelextrema(np.less, mode='clip')).
std::vector<int64_t> strict_local_minima(const torch::Tensor& signal, int64_t order);

// scipy.ndimage.gaussian_filter1d with mode 'reflect' (half-sample symmetric) and truncate 4.
torch::Tensor gaussian_smooth(const torch::Tensor& signal, double sigma);

// (A) FACT/GCD, "for each motion beat" (§3.3 A): motion beats are order-`order` minima of
// e[t] = Σ_j ‖p[t] - p[t-1]‖ (e[0] = 0); score = mean over motion beats of
// exp(-d²/(2σ²)), d = frames to the nearest music beat. 0 without motion or music beats.
struct FactBeatOptions {
  int64_t order = 5;    // GCD at 30 fps (10 at 60 fps in mint)
  double sigma = 2.12;  // GCD at 30 fps (3 at 60 fps in mint)
};
std::vector<int64_t> fact_motion_beats(const torch::Tensor& joints, int64_t order);
double beat_alignment_fact(const torch::Tensor& joints, const std::vector<int64_t>& music_beat_frames,
                           const FactBeatOptions& options);

// (B) Bailando, "for each music beat" (§3.3 B): kv[t] = mean_j ‖p[t+1] - p[t]‖ (T-1 values, the
// one-frame offset left uncorrected), Gaussian-smoothed, order-1 minima; score = mean over music
// beats (truncated to T-1 frames) of exp(-d²/(2σ²)) to the nearest motion beat.
struct BailandoBeatOptions {
  double smoothing_sigma = 5.0;  // frames, gaussian_filter
  double sigma = 3.0;            // exp(-d²/18), whatever the fps
};
std::vector<int64_t> bailando_motion_beats(const torch::Tensor& joints, double smoothing_sigma);
double beat_alignment_bailando(const torch::Tensor& joints, const std::vector<int64_t>& music_beat_frames,
                               const BailandoBeatOptions& options);

}  // namespace troupe::eval
