#include "export/bvh.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "motion/up_axis.h"

namespace troupe::exporting {

namespace {

using torch::indexing::Ellipsis;

constexpr double kDegreesPerRadian = 180.0 / M_PI;
constexpr double kEndSiteFraction = 0.5;  // of the leaf's own bone
constexpr int kDigits = 6;                // µm in metres, well inside the 1 mm the tests ask for

double unit_scale(LengthUnit units) { return units == LengthUnit::kCentimetres ? 100.0 : 1.0; }

// Euler angles (z, y, x) in radians with R = Rz(z) Ry(y) Rx(x), for matrices (..., 3, 3). At
// gimbal lock (y = ±90°) only z - x or z + x is defined; x is then set to 0.
torch::Tensor euler_zyx(const torch::Tensor& R) {
  auto at = [&](int i, int j) { return R.index({Ellipsis, i, j}); };
  const auto y = torch::asin(torch::clamp(-at(2, 0), -1.0, 1.0));
  const auto locked = torch::cos(y) < 1e-9;
  const auto z = torch::where(locked, torch::atan2(-at(0, 1), at(1, 1)), torch::atan2(at(1, 0), at(0, 0)));
  const auto x = torch::where(locked, torch::zeros_like(y), torch::atan2(at(2, 1), at(2, 2)));
  return torch::stack({z, y, x}, -1);
}

std::vector<std::vector<int>> children_of(const motion::Skeleton& skeleton) {
  std::vector<std::vector<int>> children(skeleton.num_joints());
  for (int j = 1; j < skeleton.num_joints(); ++j) children[skeleton.parents[j]].push_back(j);
  return children;
}

class BvhWriter {
 public:
  explicit BvhWriter(const BvhOptions& options)
      : skeleton_(motion::smpl_skeleton()),
        children_(children_of(skeleton_)),
        names_(joint_names(options.names)),
        scale_(unit_scale(options.units)) {
    text_.setf(std::ios::fixed);
    text_.precision(kDigits);
  }

  std::string write(const motion::SmplMotion& yup, double fps) {
    text_ << "HIERARCHY\n";
    write_joint(0, 0);
    write_motion(yup, fps);
    return text_.str();
  }

 private:
  void write_offset(const std::string& indent, const torch::Tensor& offset) {
    const auto o = offset.accessor<double, 1>();
    text_ << indent << "OFFSET " << o[0] * scale_ << " " << o[1] * scale_ << " " << o[2] * scale_ << "\n";
  }

  // Joints in depth-first order, the order MOTION lines list their channels in.
  void write_joint(int j, int depth) {
    const std::string indent(2 * depth, ' '), inner(2 * depth + 2, ' ');
    text_ << indent << (j == 0 ? "ROOT " : "JOINT ") << names_[j] << "\n" << indent << "{\n";
    write_offset(inner, j == 0 ? torch::zeros({3}, torch::kFloat64) : skeleton_.offsets[j]);
    text_ << inner
          << (j == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                     : "CHANNELS 3 Zrotation Yrotation Xrotation\n");
    depth_first_.push_back(j);
    for (int child : children_[j]) write_joint(child, depth + 1);
    if (children_[j].empty()) {
      text_ << inner << "End Site\n" << inner << "{\n";
      write_offset(inner + "  ", skeleton_.offsets[j] * kEndSiteFraction);
      text_ << inner << "}\n";
    }
    text_ << indent << "}\n";
  }

  void write_motion(const motion::SmplMotion& yup, double fps) {
    const auto degrees = (euler_zyx(motion::axis_angle_to_matrix(yup.poses)) * kDegreesPerRadian).contiguous();
    const auto angles = degrees.accessor<double, 3>();  // (T, 24, 3)
    const auto trans = (yup.trans * scale_).contiguous();
    const auto position = trans.accessor<double, 2>();
    const int64_t frames = trans.size(0);
    text_ << "MOTION\nFrames: " << frames << "\n";
    text_ << std::setprecision(10) << "Frame Time: " << 1.0 / fps << "\n" << std::setprecision(kDigits);
    for (int64_t t = 0; t < frames; ++t) {
      text_ << position[t][0] << " " << position[t][1] << " " << position[t][2];
      for (int j : depth_first_) text_ << " " << angles[t][j][0] << " " << angles[t][j][1] << " " << angles[t][j][2];
      text_ << "\n";
    }
  }

  const motion::Skeleton& skeleton_;
  const std::vector<std::vector<int>> children_;
  const std::vector<std::string>& names_;
  const double scale_;
  std::vector<int> depth_first_;
  std::ostringstream text_;
};

}  // namespace

const std::vector<std::string>& joint_names(JointNaming naming) {
  static const std::vector<std::string> mixamo = {
      "Hips",        "LeftUpLeg",    "RightUpLeg",    "Spine",     "LeftLeg",        "RightLeg",
      "Spine1",      "LeftFoot",     "RightFoot",     "Spine2",    "LeftToeBase",    "RightToeBase",
      "Neck",        "LeftShoulder", "RightShoulder", "Head",      "LeftArm",        "RightArm",
      "LeftForeArm", "RightForeArm", "LeftHand",      "RightHand", "LeftHandIndex1", "RightHandIndex1"};
  return naming == JointNaming::kMixamo ? mixamo : motion::smpl_skeleton().names;
}

std::string bvh_text(const GroupMotion& motion, int64_t dancer, const BvhOptions& options) {
  const motion::SmplMotion yup = motion::zup_to_yup({motion.smpl.poses[dancer], motion.smpl.trans[dancer]});
  return BvhWriter(options).write(yup, motion.fps);
}

void write_bvh(const std::string& path, const GroupMotion& motion, int64_t dancer, const BvhOptions& options) {
  const std::string text = bvh_text(motion, dancer, options);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace troupe::exporting
