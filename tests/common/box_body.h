#pragma once
// Licence-free stand-ins for an SMPL model in tests: SmplBody values built from boxes, and a
// writer of the .npz layout read_smpl_body reads (motion/smpl_body.h).
#include <torch/torch.h>

#include <string>

#include "core/npz.h"
#include "motion/skeleton.h"
#include "motion/smpl_body.h"

namespace troupe::testing {

// A rigid mesh: vertices (V, 3) and triangles (F, 3) all following one joint; the rest joints are
// the SMPL skeleton's at the origin (FK of the zero pose) and no pose blend shapes.
inline motion::SmplBody rigid_body(const torch::Tensor& vertices, const torch::Tensor& faces,
                                   const torch::Tensor& joint_of_vertex) {
  const auto& skeleton = motion::smpl_skeleton();
  motion::SmplBody body;
  body.v_template = vertices.to(torch::kFloat64);
  const int64_t V = vertices.size(0);
  body.posedirs = torch::zeros({207, V * 3}, torch::kFloat64);
  body.joints = motion::forward_kinematics_axis_angle(skeleton, torch::zeros({24, 3}, torch::kFloat64),
                                                      torch::zeros({3}, torch::kFloat64));
  body.weights = torch::one_hot(joint_of_vertex, 24).to(torch::kFloat64);
  body.faces = faces.to(torch::kInt64);
  return body;
}

struct Mesh {
  torch::Tensor vertices;  // (V, 3) float64
  torch::Tensor faces;     // (F, 3) int64
};

// A box with corners centre ± a ± b ± c, each face cut into n x n squares of two triangles:
// 6 (n + 1)^2 vertices (edges repeated per face) and 12 n^2 triangles.
inline Mesh box_mesh(const torch::Tensor& centre, const torch::Tensor& a, const torch::Tensor& b,
                     const torch::Tensor& c, int64_t n = 1) {
  const torch::Tensor axes[3] = {a, b, c};
  const auto steps = torch::linspace(-1, 1, n + 1, torch::kFloat64);
  const auto s = steps.reshape({-1, 1, 1}), t = steps.reshape({1, -1, 1});
  std::vector<torch::Tensor> vertices;
  std::vector<int64_t> faces;
  for (int k = 0; k < 3; ++k)
    for (double side : {-1.0, 1.0}) {
      const auto& u = axes[(k + 1) % 3];
      const auto& v = axes[(k + 2) % 3];
      const int64_t first = static_cast<int64_t>(vertices.size()) * (n + 1) * (n + 1);
      vertices.push_back((centre + side * axes[k] + s * u + t * v).reshape({-1, 3}));
      for (int64_t i = 0; i < n; ++i)
        for (int64_t j = 0; j < n; ++j) {
          const int64_t p = first + i * (n + 1) + j, q = p + n + 1;  // q: the next row
          faces.insert(faces.end(), {p, q, q + 1, p, q + 1, p + 1});
        }
    }
  return {torch::cat(vertices), torch::tensor(faces).reshape({-1, 3})};
}

// A cube of half-size `half` centred on the pelvis, moving with the root.
inline motion::SmplBody cube_body(double half) {
  const auto e = torch::eye(3, torch::kFloat64) * half;
  const auto centre = torch::zeros({3}, torch::kFloat64);  // the rest pelvis is at the origin
  const Mesh cube = box_mesh(centre, e[0], e[1], e[2]);
  return rigid_body(cube.vertices, cube.faces, torch::zeros({cube.vertices.size(0)}, torch::kInt64));
}

// One box per SMPL bone, from the parent joint to the child, `half_width` either side of the
// bone, following the parent joint: a body whose skin moves exactly with the skeleton. With
// subdivisions = 7 it has about SMPL's size (8832 vertices, 13524 triangles; SMPL: 6890, 13776).
inline motion::SmplBody bone_box_body(double half_width, int64_t subdivisions = 1) {
  const auto& skeleton = motion::smpl_skeleton();
  const auto rest = motion::forward_kinematics_axis_angle(skeleton, torch::zeros({24, 3}, torch::kFloat64),
                                                          torch::zeros({3}, torch::kFloat64));
  std::vector<torch::Tensor> vertices, faces;
  std::vector<int64_t> joint_of_vertex;
  int64_t first = 0;
  for (int64_t child = 1; child < 24; ++child) {
    const int64_t parent = skeleton.parents[child];
    const auto half_axis = (rest[child] - rest[parent]) / 2;
    // Two directions across the bone: any vector not along it, made perpendicular twice.
    auto across = torch::cross(half_axis, torch::tensor({0.3, 0.5, 0.8}, torch::kFloat64), 0);
    across = across / across.norm() * half_width;
    auto across2 = torch::cross(half_axis, across, 0);
    across2 = across2 / across2.norm() * half_width;
    const Mesh box = box_mesh(rest[parent] + half_axis, half_axis, across, across2, subdivisions);
    vertices.push_back(box.vertices);
    faces.push_back(box.faces + first);
    first += box.vertices.size(0);
    joint_of_vertex.insert(joint_of_vertex.end(), box.vertices.size(0), parent);
  }
  return rigid_body(torch::cat(vertices), torch::cat(faces), torch::tensor(joint_of_vertex));
}

// Writes `body` as an SMPL .npz (posedirs (V, 3, 207), J_regressor picking one vertex per joint
// placed at the joint and in no triangle).
inline void write_smpl_npz(const std::string& path, const motion::SmplBody& body) {
  const int64_t V = body.num_vertices();
  const auto vertices = torch::cat({body.v_template, body.joints});
  const auto regressor = torch::cat({torch::zeros({24, V}, torch::kFloat64), torch::eye(24, torch::kFloat64)}, 1);
  const auto weights = torch::cat({body.weights, torch::eye(24, torch::kFloat64)});
  const auto posedirs = torch::zeros({V + 24, 3, 207}, torch::kFloat64);
  const auto add = [](NpzWriter& npz, const std::string& name, const torch::Tensor& t) {
    const auto f = t.to(torch::kFloat32).contiguous();
    npz.add_float32(name, std::vector<size_t>(f.sizes().begin(), f.sizes().end()), f.data_ptr<float>());
  };
  NpzWriter npz;
  add(npz, "v_template", vertices);
  add(npz, "posedirs", posedirs);
  add(npz, "J_regressor", regressor);
  add(npz, "weights", weights);
  add(npz, "f", body.faces);
  npz.write(path);
}

}  // namespace troupe::testing
