#include "motion/smpl_body.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/box_body.h"
#include "common/error_of.h"
#include "core/npz.h"
#include "motion/rotations.h"

namespace troupe::motion {
namespace {
namespace fs = std::filesystem;

const std::string kToyModel = std::string(TROUPE_TEST_DATA) + "/smpl/toy_smpl.npz";

torch::Tensor tensor_of(const NpyArray& a) {
  return torch::tensor(a.data, torch::kFloat64).reshape(std::vector<int64_t>(a.shape.begin(), a.shape.end()));
}

std::string temp_file(const std::string& name) {
  return (fs::temp_directory_path() / ("troupe_smpl_" + std::to_string(::getpid()) + "_" + name)).string();
}

// The toy model with one member replaced (or removed when `value` is undefined).
std::string toy_model_with(const std::string& key, const torch::Tensor& value) {
  const Npz toy = read_npz(kToyModel);
  NpzWriter npz;
  for (const auto& [name, array] : toy.arrays)
    if (name != key) npz.add(name, array);
  if (value.defined()) {
    const auto f = value.to(torch::kFloat32).contiguous();
    npz.add_float32(key, std::vector<size_t>(f.sizes().begin(), f.sizes().end()), f.data_ptr<float>());
  }
  const std::string path = temp_file(key + ".npz");
  npz.write(path);
  return path;
}

TEST(SmplBody, SkinningMatchesTheNumpyReference) {
  // tests/data/smpl/make_reference.py: smplx's lbs() in NumPy/SciPy on a random SMPL-layout model.
  const SmplBody body = read_smpl_body(kToyModel);
  const Npz reference = read_npz(std::string(TROUPE_TEST_DATA) + "/smpl/lbs_reference.npz");
  const auto vertices = skin(body, {tensor_of(reference.array("poses")), tensor_of(reference.array("trans"))});
  const auto expected = tensor_of(reference.array("vertices"));
  ASSERT_EQ(vertices.sizes(), expected.sizes());
  EXPECT_LT((vertices - expected).abs().max().item<double>(), 1e-9);
}

TEST(SmplBody, KeepsLeadingDimensions) {
  const SmplBody body = read_smpl_body(kToyModel);
  torch::manual_seed(2);
  const auto poses = 0.5 * torch::randn({2, 3, 24, 3}, torch::kFloat64), trans = torch::randn({2, 3, 3}, torch::kFloat64);
  const auto grouped = skin(body, {poses, trans});
  ASSERT_EQ(grouped.sizes(), (std::vector<int64_t>{2, 3, body.num_vertices(), 3}));
  const auto flat = skin(body, {poses.reshape({6, 24, 3}), trans.reshape({6, 3})});
  EXPECT_TRUE(torch::allclose(grouped.reshape({6, -1, 3}), flat, 0, 1e-12));
}

TEST(SmplBody, RestPoseIsTheTemplateWithThePelvisAtTheRoot) {
  const SmplBody body = read_smpl_body(kToyModel);
  const auto root = torch::tensor({1.0, -2.0, 0.5}, torch::kFloat64);
  const auto vertices = skin(body, {torch::zeros({24, 3}, torch::kFloat64), root});
  // The file's float32 weights sum to 1 only to float32 rounding, hence the tolerance.
  EXPECT_LT((vertices - (body.v_template - body.joints[0] + root)).abs().max().item<double>(), 1e-6);
}

TEST(SmplBody, RigidBoxesTurnWithTheirJoint) {
  // Bone boxes follow their parent joint: turning the root by R turns every vertex about the pelvis.
  const SmplBody body = testing::bone_box_body(0.05);
  auto poses = torch::zeros({24, 3}, torch::kFloat64);
  poses[0] = torch::tensor({0.3, -1.1, 0.4}, torch::kFloat64);
  const auto root = torch::tensor({0.2, 0.9, -0.3}, torch::kFloat64);
  const auto R = axis_angle_to_matrix(poses[0]);
  const auto expected = (body.v_template - body.joints[0]).matmul(R.t()) + root;
  EXPECT_TRUE(torch::allclose(skin(body, {poses, root}), expected, 0, 1e-12));
}

TEST(SmplBody, WrittenBoxBodyReadsBack) {
  const SmplBody boxes = testing::bone_box_body(0.05);
  const std::string path = temp_file("boxes.npz");
  testing::write_smpl_npz(path, boxes);
  const SmplBody read = read_smpl_body(path);
  EXPECT_EQ(read.path, path);
  EXPECT_TRUE(torch::allclose(read.joints, boxes.joints, 0, 1e-6));
  EXPECT_TRUE(torch::equal(read.faces, boxes.faces));
  fs::remove(path);
}

TEST(SmplBody, BadFilesAreRefusedNamingTheFileAndTheKey) {
  const auto expect_refused = [](const std::string& path, const std::string& words) {
    const std::string message = testing::error_of([&] { read_smpl_body(path); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
    fs::remove(path);
  };
  const SmplBody toy = read_smpl_body(kToyModel);
  const int64_t V = toy.num_vertices();
  expect_refused(toy_model_with("posedirs", {}), "posedirs");
  expect_refused(toy_model_with("J_regressor", torch::ones({52, V})), "J_regressor has shape (52, 40)");
  expect_refused(toy_model_with("f", torch::full({2, 3}, static_cast<double>(V))), "outside v_template");
  auto kintree = torch::stack({torch::arange(-1, 23), torch::arange(24)}).to(torch::kFloat64);
  expect_refused(toy_model_with("kintree_table", kintree), "kintree_table gives joint 2 the parent 1");
  auto nan_template = toy.v_template.clone();
  nan_template[3][1] = std::nan("");
  expect_refused(toy_model_with("v_template", nan_template), "non-finite");
  const std::string text = temp_file("not_a_model.npz");
  std::ofstream(text) << "not a zip";
  expect_refused(text, "plain arrays");
}

}  // namespace
}  // namespace troupe::motion
