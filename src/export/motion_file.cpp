#include "export/motion_file.h"

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/input.h"
#include "core/npz.h"
#include "data/aioz.h"
#include "motion/contacts.h"
#include "motion/skeleton.h"

namespace troupe::exporting {

namespace {

constexpr char kUpAxis[] = "z";
constexpr int64_t kPoseValues = motion::kSmplJoints * 3;

// Throws unless `values` has exactly the shape `expected` and only finite values; the message
// names the file, the key and, for a bad value, the dancer and frame it belongs to.
void check_array(const std::string& path, const std::string& key, const torch::Tensor& values,
                 const std::vector<int64_t>& expected) {
  if (values.sizes().vec() != expected)
    fail_file(path, "key '" + key + "' has shape " + shape_text(values.sizes()) + ", expected " + shape_text(expected) +
                        " (dancers, frames, ...)");
  const auto bad = torch::isfinite(values).logical_not().nonzero();
  if (bad.size(0) > 0)
    fail_file(path, "key '" + key + "' holds a non-finite value at dancer " +
                        std::to_string(bad[0][0].item<int64_t>()) + ", frame " +
                        std::to_string(bad[0][1].item<int64_t>()));
}

void check_motion(const std::string& path, const GroupMotion& m) {
  const auto& poses = m.smpl.poses;
  if (poses.dim() != 4 || poses.size(0) < 1 || poses.size(1) < 1)
    fail_file(path, "key 'poses' has shape " + shape_text(poses.sizes()) +
                        ", expected at least one dancer and one frame of 24 joints");
  const int64_t C = m.dancers(), T = m.frames(), J = motion::kSmplJoints;
  check_array(path, "poses", poses, {C, T, J, 3});
  check_array(path, "trans", m.smpl.trans, {C, T, 3});
  check_array(path, "joints", m.joints, {C, T, J, 3});
  check_array(path, "contacts", m.contacts, {C, T, 4});
  check_fps(path + ": key 'fps'", m.fps);
}

torch::Tensor to_tensor(const NpyArray& array) {
  std::vector<int64_t> sizes(array.shape.begin(), array.shape.end());
  return torch::tensor(array.data, torch::kFloat64).reshape(sizes);
}

// The member as a float64 tensor; poses arrive as (C, T, 72) and become (C, T, 24, 3).
torch::Tensor read_poses(const Npz& npz) {
  const auto poses = to_tensor(npz.array("poses"));
  if (poses.dim() != 3 || poses.size(-1) != kPoseValues || poses.size(0) < 1 || poses.size(1) < 1)
    fail_file(npz.path, "key 'poses' has shape " + shape_text(poses.sizes()) + ", expected (dancers, frames, 72)");
  return poses.reshape({poses.size(0), poses.size(1), motion::kSmplJoints, 3});
}

double read_fps(const Npz& npz) {
  const NpyArray& fps = npz.array("fps");
  if (fps.size() != 1) fail_file(npz.path, "key 'fps' has shape " + shape_text(fps.shape) + ", expected a number");
  return fps.data[0];
}

void add_float32(NpzWriter& npz, const std::string& key, const torch::Tensor& values, std::vector<int64_t> sizes) {
  const auto data = values.to(torch::kFloat32).contiguous();
  npz.add_float32(key, std::vector<size_t>(sizes.begin(), sizes.end()), data.data_ptr<float>());
}

}  // namespace

GroupMotion group_motion_from_smpl(const motion::SmplMotion& zup, double fps) {
  const motion::SmplMotion smpl{zup.poses.to(torch::kFloat64), zup.trans.to(torch::kFloat64)};
  const auto joints = motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), smpl.poses, smpl.trans);
  return GroupMotion{smpl, joints, motion::foot_contacts(joints), fps};
}

GroupMotion read_group_motion(const std::string& path) try {
  const Npz npz = read_npz(path);
  GroupMotion m;
  m.smpl.poses = read_poses(npz);
  m.smpl.trans = to_tensor(npz.array("trans"));
  m.joints = to_tensor(npz.array("joints"));
  m.contacts = to_tensor(npz.array("contacts"));
  m.fps = read_fps(npz);
  const std::string& up = npz.string("up");
  if (up != kUpAxis) fail_file(path, "key 'up' is " + quote(up) + ", expected \"" + kUpAxis + "\" (Troupe motion is Z-up)");
  check_motion(path, m);
  return m;
} catch (const std::bad_alloc&) {
  fail_file(path, "out of memory reading the motion");
} catch (const c10::Error& e) {  // torch's allocator says so this way
  fail_file(path, "cannot hold the motion in memory: " + clip(e.what_without_backtrace()));
}

void write_group_motion(const std::string& path, const GroupMotion& m) {
  check_motion(path, m);
  const int64_t C = m.dancers(), T = m.frames();
  NpzWriter npz;
  add_float32(npz, "poses", m.smpl.poses, {C, T, kPoseValues});
  add_float32(npz, "trans", m.smpl.trans, {C, T, 3});
  add_float32(npz, "joints", m.joints, {C, T, motion::kSmplJoints, 3});
  add_float32(npz, "contacts", m.contacts, {C, T, 4});
  npz.add("fps", NpyArray{{}, {m.fps}, "<f8"});
  npz.add_string("up", kUpAxis);
  npz.write(path);
}

GroupMotion read_motion_input(const std::string& path) {
  if (std::filesystem::path(path).extension() != ".pkl") return read_group_motion(path);
  const data::GroupSequence sequence = data::read_sequence(path, std::filesystem::path(path).stem().string());
  return group_motion_from_smpl(sequence.motion, data::kAiozFps);
}

}  // namespace troupe::exporting
