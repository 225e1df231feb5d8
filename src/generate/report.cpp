#include "generate/report.h"

#include <algorithm>
#include <limits>

#include "eval/beat_alignment.h"
#include "eval/pfc.h"
#include "motion/contacts.h"
#include "motion/skeleton.h"

namespace troupe::generate {

namespace {

using nlohmann::json;

// Root distances (C, C, T) on the floor; the diagonal is +inf.
torch::Tensor pair_distances(const torch::Tensor& trans) {
  const auto xy = trans.narrow(-1, 0, 2);                                   // (C, T, 2)
  auto d = (xy.unsqueeze(1) - xy.unsqueeze(0)).norm(2, -1);                 // (C, C, T)
  const auto dancers = trans.size(0);
  d.masked_fill_(torch::eye(dancers, torch::kBool).unsqueeze(-1), std::numeric_limits<double>::infinity());
  return d;
}

// Mean horizontal speed (m/s) of foot joints while the model marks them in contact; 0 without contact.
double foot_skate(const torch::Tensor& joints, const torch::Tensor& contacts) {
  const auto speeds = motion::planted_foot_speeds(joints, contacts, kFps);
  return speeds.numel() == 0 ? 0.0 : speeds.mean().item<double>();
}

json dancer_report(const Dance& dance, const torch::Tensor& distances, int64_t d, const ReportContext& context) {
  const auto joints = dance.joints[d];
  const auto nearest = distances[d].amin(0);  // (T,)
  const double beat = context.beat_frames.empty()
                          ? 0.0
                          : eval::beat_alignment_bailando(joints, context.beat_frames, eval::BailandoBeatOptions{});
  return {{"dancer", d},
          {"min_root_distance_m", distances.size(0) > 1 ? nearest.min().item<double>() : 0.0},
          {"frames_below_min_distance", (nearest < context.close_distance).sum().item<int64_t>()},
          {"foot_skate_mps", foot_skate(joints, dance.contacts[d])},
          {"beat_alignment", beat},
          {"pfc", eval::physical_foot_contact(joints.to(torch::kFloat64)).item<double>()},
          {"trajectory_error_max_m",
           (dance.trans[d].narrow(-1, 0, 2) - dance.requested[d]).norm(2, -1).max().item<double>()}};
}

}  // namespace

json dance_report(const Dance& dance, const ReportContext& context) {
  const auto distances = pair_distances(dance.trans.to(torch::kFloat64));
  json dancers = json::array();
  double skate = 0, beat = 0, pfc = 0, error = 0;
  for (int64_t d = 0; d < dance.poses.size(0); ++d) {
    dancers.push_back(dancer_report(dance, distances, d, context));
    skate += dancers.back()["foot_skate_mps"].get<double>();
    beat += dancers.back()["beat_alignment"].get<double>();
    pfc += dancers.back()["pfc"].get<double>();
    error = std::max(error, dancers.back()["trajectory_error_max_m"].get<double>());
  }
  const auto count = static_cast<double>(dance.poses.size(0));
  const auto nearest = distances.amin({0, 1});  // (T,) closest pair per frame
  json group = {{"min_root_distance_m", count > 1 ? nearest.min().item<double>() : 0.0},
                {"frames_below_min_distance", count > 1 ? (nearest < context.close_distance).sum().item<int64_t>() : 0},
                {"min_distance_threshold_m", context.close_distance},
                {"foot_skate_mps", skate / count},
                {"beat_alignment", beat / count},
                {"pfc", pfc / count},
                {"trajectory_error_max_m", error}};
  return {{"song", context.song},
          {"model", context.model_id},
          {"seed", context.seed},
          {"sampling", {{"steps", context.sampling_steps}, {"guidance_weight", context.guidance_weight}, {"eta", context.eta}}},
          {"dancers", dance.poses.size(0)},
          {"frames", dance.frames()},
          {"fps", kFps},
          {"trajectory_source", dance.trajectory_source},
          {"foot_lock", dance.feet_locked},
          {"timings_s", context.seconds},
          {"group", group},
          {"per_dancer", dancers}};
}

}  // namespace troupe::generate
