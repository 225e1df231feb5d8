#include "generate/start_pose.h"

#include <filesystem>

#include "core/error.h"
#include "data/aioz.h"
#include "export/motion_file.h"

namespace troupe::generate {

StartPose read_start_pose(const std::string& path, int64_t dancer, int64_t frame) {
  const std::string ext = std::filesystem::path(path).extension().string();
  motion::SmplMotion m;
  if (ext == ".npz") {
    m = exporting::read_group_motion(path).smpl;
  } else if (ext == ".pkl") {
    m = data::read_sequence(path, std::filesystem::path(path).stem().string()).motion;
  } else {
    fail_file(path, "not a motion file for --start-pose: expected a Troupe motion.npz or an AIOZ-GDance .pkl");
  }
  const int64_t dancers = m.poses.size(0), frames = m.poses.size(1);
  if (dancer < 0 || dancer >= dancers)
    fail_file(path, "has dancers 0 to " + std::to_string(dancers - 1) + ", not " + std::to_string(dancer));
  if (frame < 0 || frame >= frames)
    fail_file(path, "has frames 0 to " + std::to_string(frames - 1) + ", not " + std::to_string(frame));
  return {m.poses[dancer][frame].to(torch::kFloat64).clone(), m.trans[dancer][frame][2].item<double>()};
}

StartPoseKnown start_pose_known(const StartPose& pose, const motion::Normalizer& normalizer, int64_t dancers,
                                int64_t window) {
  // Two still frames: encode_motion reads contacts from movement, which the mask leaves out.
  const auto poses = pose.poses.unsqueeze(0).expand({2, -1, -1});
  const auto trans = torch::tensor({0.0, 0.0, pose.height}, torch::kFloat64).unsqueeze(0).expand({2, -1});
  const auto frame = normalizer.normalize_unclipped(motion::encode_motion({poses, trans}))[0].to(torch::kFloat32);
  auto values = torch::zeros({1, dancers, window, motion::kFrameDim}, torch::kFloat32);
  values.select(2, 0).copy_(frame.expand({1, dancers, -1}));
  auto mask = torch::zeros({1, 1, window, motion::kFrameDim}, torch::kBool);
  mask[0][0][0].narrow(0, kStartPoseBegin, kStartPoseEnd - kStartPoseBegin).fill_(true);
  return {values, mask};
}

}  // namespace troupe::generate
