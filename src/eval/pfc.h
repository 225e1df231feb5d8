#pragma once
// PFC (Physical Foot Contact) exactly as EDGE's eval_pfc.py computes it (metrics.md §3.4).
#include <torch/torch.h>

namespace troupe::eval {

// EDGE's frame time; PFC depends on fps (foot speeds are in m/frame), so keep 30 fps.
constexpr double kPfcFrameTime = 1.0 / 30.0;
constexpr double kPfcScale = 1e4;

// PFC of each sequence, ×10⁴: joints (..., S, 24, 3) Z-up metres -> (...). With r the pelvis:
//   â[t] = ‖(a_x, a_y, max(a_z, 0))‖ / max over t, a = second difference of r / DT², t = 1..S-2;
//   s_f[t] = ‖xy(f[t+1] - f[t])‖ in m/frame for t = 1..S-2 (backward difference at frames 2..S-1,
//   EDGE's one-frame offset kept);
//   PFC = 10⁴ · mean_t min(s_Lankle, s_Ltoe) · min(s_Rankle, s_Rtoe) · â[t].
// One deviation: EDGE divides 0/0 when the pelvis never accelerates; here â is then 0.
torch::Tensor physical_foot_contact(const torch::Tensor& joints_zup);

}  // namespace troupe::eval
