#include "export/smpl_files.h"

#include "core/npz.h"
#include "data/pickle.h"
#include "motion/up_axis.h"

namespace troupe::exporting {

namespace {

constexpr int64_t kAmassPoseValues = 156;  // SMPL-H: 52 joints
constexpr int64_t kAmassBodyValues = 66;   // its first 22 joints, SMPL's joints 0-21
constexpr size_t kAmassBetas = 16;
constexpr char kAmassGender[] = "neutral";

NpyArray npy_array(const torch::Tensor& values, const std::string& dtype) {
  const auto flat = values.to(torch::kFloat64).contiguous();
  const double* data = flat.data_ptr<double>();
  return NpyArray{std::vector<size_t>(values.sizes().begin(), values.sizes().end()),
                  std::vector<double>(data, data + flat.numel()), dtype};
}

data::PickleValue float32_array(const torch::Tensor& values) {
  return data::PickleValue::array(npy_array(values, "<f4"));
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
  const int64_t T = motion.frames();
  auto poses = torch::zeros({T, kAmassPoseValues}, torch::kFloat64);
  poses.narrow(1, 0, kAmassBodyValues).copy_(motion.smpl.poses[dancer].reshape({T, -1}).narrow(1, 0, kAmassBodyValues));
  NpzWriter npz;
  npz.add("poses", npy_array(poses, "<f8"));
  npz.add("trans", npy_array(motion.smpl.trans[dancer], "<f8"));
  npz.add("betas", NpyArray{{kAmassBetas}, std::vector<double>(kAmassBetas, 0.0), "<f8"});
  npz.add_string("gender", kAmassGender);
  npz.add("mocap_framerate", NpyArray{{}, {motion.fps}, "<f8"});
  npz.write(path);
}

}  // namespace troupe::exporting
