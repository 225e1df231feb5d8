#include "motion/smpl_body.h"

#include "core/error.h"
#include "core/npz.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"

namespace troupe::motion {
namespace {

constexpr int64_t kPoseFeatures = 9 * (kSmplJoints - 1);  // (R_j - I) of every joint but the root

torch::Tensor tensor_of(const NpyArray& array) {
  std::vector<int64_t> shape(array.shape.begin(), array.shape.end());
  return torch::tensor(array.data, torch::kFloat64).reshape(shape);
}

// The member `key` with the expected shape; -1 in `expected` accepts any size there.
torch::Tensor member(const Npz& npz, const std::string& key, const std::vector<int64_t>& expected,
                     const std::string& meaning) {
  const auto t = tensor_of(npz.array(key));
  bool matches = t.dim() == static_cast<int64_t>(expected.size());
  for (size_t d = 0; matches && d < expected.size(); ++d) matches = expected[d] < 0 || t.size(d) == expected[d];
  if (!matches) fail_file(npz.path, key + " has shape " + shape_text(t.sizes()) + ", expected " + meaning);
  if (!torch::isfinite(t).all().item<bool>()) fail_file(npz.path, key + " holds a non-finite value");
  return t;
}

void check_kintree(const Npz& npz) {
  if (!npz.arrays.count("kintree_table")) return;
  const auto table = member(npz, "kintree_table", {2, kSmplJoints}, "(2, 24)");
  const auto& parents = smpl_skeleton().parents;
  for (int64_t j = 1; j < kSmplJoints; ++j)
    if (table[0][j].item<int64_t>() != parents[j])
      fail_file(npz.path, "kintree_table gives joint " + std::to_string(j) + " the parent " +
                              std::to_string(table[0][j].item<int64_t>()) + "; SMPL's is " +
                              std::to_string(parents[j]));
}

Npz read_model_file(const std::string& path) {
  try {
    return read_npz(path);
  } catch (const Error& e) {
    // A J_regressor pickled as a scipy sparse matrix is the usual cause of an unreadable member.
    throw Error(std::string(e.what()) +
                " (expected an SMPL model .npz of plain arrays; a J_regressor saved as a scipy sparse matrix must be made dense)");
  }
}

}  // namespace

SmplBody read_smpl_body(const std::string& path) {
  const Npz npz = read_model_file(path);
  SmplBody body;
  body.path = path;
  body.v_template = member(npz, "v_template", {-1, 3}, "(V, 3)");
  const int64_t V = body.v_template.size(0);
  const auto posedirs = member(npz, "posedirs", {V, 3, kPoseFeatures}, "(V, 3, 207) for SMPL's 24 joints");
  body.posedirs = posedirs.reshape({V * 3, kPoseFeatures}).t().contiguous();
  const auto regressor = member(npz, "J_regressor", {kSmplJoints, V}, "(24, V): SMPL's 24 joints, dense");
  body.joints = regressor.matmul(body.v_template);
  body.weights = member(npz, "weights", {V, kSmplJoints}, "(V, 24)");
  body.faces = member(npz, "f", {-1, 3}, "(F, 3)").to(torch::kInt64);
  if (body.faces.numel() == 0) fail_file(path, "f holds no triangle");
  if (body.faces.min().item<int64_t>() < 0 || body.faces.max().item<int64_t>() >= V)
    fail_file(path, "f indexes a vertex outside v_template's " + std::to_string(V));
  check_kintree(npz);
  return body;
}

torch::Tensor skin(const SmplBody& body, const SmplMotion& motion) {
  const auto& poses = motion.poses;
  if (poses.dim() < 2 || poses.size(-2) != kSmplJoints || poses.size(-1) != 3)
    throw Error("skin: poses must be (..., 24, 3) axis-angle");
  auto lead = poses.sizes().vec();
  lead.resize(lead.size() - 2);
  const int64_t V = body.num_vertices();
  const auto R = axis_angle_to_matrix(poses.reshape({-1, kSmplJoints, 3}).to(torch::kFloat64));  // (N, 24, 3, 3)
  const int64_t N = R.size(0);

  // Pose blend shapes: the rest mesh corrected for this pose, still in the rest frame.
  const auto pose_feature = (R.narrow(1, 1, kSmplJoints - 1) - torch::eye(3, torch::kFloat64)).reshape({N, -1});
  const auto posed = body.v_template + pose_feature.matmul(body.posedirs).view({N, V, 3});

  // Each joint's world rotation and position down the chain, the root at its rest joint.
  const auto& parents = smpl_skeleton().parents;
  const auto& J = body.joints;
  std::vector<torch::Tensor> rotation(kSmplJoints), position(kSmplJoints);
  rotation[0] = R.select(1, 0);
  position[0] = J[0].expand({N, 3});
  for (int64_t j = 1; j < kSmplJoints; ++j) {
    const int p = parents[j];
    rotation[j] = rotation[p].matmul(R.select(1, j));
    position[j] = position[p] + rotation[p].matmul(J[j] - J[p]);
  }
  const auto world_rotation = torch::stack(rotation, 1);  // (N, 24, 3, 3)
  // Translation of the map rest point -> posed point: position_j - rotation_j · J_j.
  const auto world_shift = torch::stack(position, 1) - world_rotation.matmul(J.unsqueeze(-1)).squeeze(-1);

  const auto blend_rotation = torch::einsum("vj,njab->nvab", {body.weights, world_rotation});  // (N, V, 3, 3)
  const auto blend_shift = torch::einsum("vj,nja->nva", {body.weights, world_shift});
  auto vertices = blend_rotation.matmul(posed.unsqueeze(-1)).squeeze(-1) + blend_shift;
  // Move the pelvis from its rest place to the root position.
  const auto root = motion.trans.reshape({N, 1, 3}).to(torch::kFloat64);
  vertices = vertices + (root - J[0]);
  lead.push_back(V);
  lead.push_back(3);
  return vertices.reshape(lead);
}

}  // namespace troupe::motion
