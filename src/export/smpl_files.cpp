#include "export/smpl_files.h"

#include "core/npz.h"
#include "data/pickle.h"
#include "motion/up_axis.h"

namespace troupe::exporting {

namespace {

constexpr int64_t kBodyValues = 66;  // SMPL's joints 0-21, the first 22 joints of SMPL-H and SMPL-X
constexpr char kGender[] = "neutral";

// What differs between the two body models' animation files.
struct PoseFileLayout {
  int64_t pose_values;  // 3 per joint
  size_t betas;
  const char* frame_rate_key;
};
constexpr PoseFileLayout kAmass{156, 16, "mocap_framerate"};    // SMPL-H: 52 joints
constexpr PoseFileLayout kSmplx{165, 10, "mocap_frame_rate"};   // SMPL-X: 55 joints

NpyArray npy_array(const torch::Tensor& values, const std::string& dtype) {
  const auto flat = values.to(torch::kFloat64).contiguous();
  const double* data = flat.data_ptr<double>();
  return NpyArray{std::vector<size_t>(values.sizes().begin(), values.sizes().end()),
                  std::vector<double>(data, data + flat.numel()), dtype};
}

data::PickleValue float32_array(const torch::Tensor& values) {
  return data::PickleValue::array(npy_array(values, "<f4"));
}

// SMPL's body joints first, every other joint of the larger model left at zero; Z-up, float64.
void write_pose_file(const std::string& path, const GroupMotion& motion, int64_t dancer, const PoseFileLayout& layout) {
  const int64_t T = motion.frames();
  auto poses = torch::zeros({T, layout.pose_values}, torch::kFloat64);
  poses.narrow(1, 0, kBodyValues).copy_(motion.smpl.poses[dancer].reshape({T, -1}).narrow(1, 0, kBodyValues));
  NpzWriter npz;
  npz.add("poses", npy_array(poses, "<f8"));
  npz.add("trans", npy_array(motion.smpl.trans[dancer], "<f8"));
  npz.add("betas", NpyArray{{layout.betas}, std::vector<double>(layout.betas, 0.0), "<f8"});
  npz.add_string("gender", kGender);
  npz.add(layout.frame_rate_key, NpyArray{{}, {motion.fps}, "<f8"});
  npz.write(path);
}

}  // namespace

void write_aistpp_pkl(const std::string& path, const GroupMotion& motion, int64_t dancer) {
  const motion::SmplMotion yup = motion::zup_to_yup({motion.smpl.poses[dancer], motion.smpl.trans[dancer]});
  using data::PickleValue;
  const PickleValue pkl = PickleValue::dict({
      {PickleValue::str("smpl_poses"), float32_array(yup.poses.reshape({motion.frames(), -1}))},
      {PickleValue::str("smpl_trans"), float32_array(yup.trans)},
      {PickleValue::str("smpl_scaling"), float32_array(torch::ones({1}, torch::kFloat64))},
  });
  data::write_pickle(path, pkl);
}

void write_amass_npz(const std::string& path, const GroupMotion& motion, int64_t dancer) {
  write_pose_file(path, motion, dancer, kAmass);
}

void write_smplx_npz(const std::string& path, const GroupMotion& motion, int64_t dancer) {
  write_pose_file(path, motion, dancer, kSmplx);
}

}  // namespace troupe::exporting
