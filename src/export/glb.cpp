#include "export/glb.h"

#include <tiny_gltf.h>

#include <array>
#include <cmath>
#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "motion/up_axis.h"
#include "viewer/palette.h"

namespace troupe::exporting {

namespace {

using Vec3 = std::array<double, 3>;
using torch::indexing::Slice;

constexpr int kCapsuleSegments = 10;  // around the bone
constexpr int kCapsuleRings = 3;      // per hemispherical cap
constexpr double kHeadRadius = 0.09;
constexpr Vec3 kHeadTop = {0.0, 0.1, 0.0};  // the head's capsule runs up from the head joint

// Radius of the capsule on the bone from joint j's parent to j (j = 0 has no bone).
constexpr double kBoneRadius[motion::kSmplJoints] = {0.0,  0.07, 0.07,  0.1,   0.065, 0.065, 0.1,   0.05,
                                                     0.05, 0.1,  0.04,  0.04,  0.06,  0.05,  0.05,  0.05,
                                                     0.05, 0.05, 0.045, 0.045, 0.04,  0.04,  0.035, 0.035};

Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& a) { return (1.0 / std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])) * a; }

// The body every dancer shares, in the bind pose (all rotations identity, pelvis at the origin).
struct BodyMesh {
  std::vector<float> positions, normals, weights;  // 3, 3 and 4 per vertex
  std::vector<uint16_t> joints, indices;           // 4 per vertex; 3 per triangle

  uint16_t vertex_count() const { return static_cast<uint16_t>(positions.size() / 3); }

  void add_vertex(const Vec3& position, const Vec3& normal, int joint) {
    for (int k = 0; k < 3; ++k) positions.push_back(static_cast<float>(position[k]));
    for (int k = 0; k < 3; ++k) normals.push_back(static_cast<float>(normal[k]));
    joints.insert(joints.end(), {static_cast<uint16_t>(joint), 0, 0, 0});
    weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  }

  // A capsule around the segment a-b, moved rigidly by `joint`: a pole, 2 * kCapsuleRings rings
  // of kCapsuleSegments vertices (a's cap, then b's), another pole; triangles wind
  // counter-clockwise seen from outside.
  void add_capsule(const Vec3& a, const Vec3& b, double radius, int joint) {
    const Vec3 w = normalized(b - a);
    const Vec3 u = normalized(cross(w, std::fabs(w[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
    const Vec3 v = cross(w, u);
    const uint16_t bottom = vertex_count();
    add_vertex(a - radius * w, -1.0 * w, joint);
    for (int ring = 0; ring < 2 * kCapsuleRings; ++ring) {
      const bool at_b = ring >= kCapsuleRings;
      const double phi = M_PI / 2 * ((at_b ? ring - kCapsuleRings : ring + 1 - kCapsuleRings) / double(kCapsuleRings));
      for (int s = 0; s < kCapsuleSegments; ++s) {
        const double theta = 2 * M_PI * s / kCapsuleSegments;
        const Vec3 normal = std::cos(phi) * (std::cos(theta) * u + std::sin(theta) * v) + std::sin(phi) * w;
        add_vertex((at_b ? b : a) + radius * normal, normal, joint);
      }
    }
    add_vertex(b + radius * w, w, joint);
    const uint16_t top = vertex_count() - 1;
    auto ring_vertex = [&](int ring, int s) {
      return uint16_t(bottom + 1 + ring * kCapsuleSegments + s % kCapsuleSegments);
    };
    for (int s = 0; s < kCapsuleSegments; ++s) {
      indices.insert(indices.end(), {bottom, ring_vertex(0, s + 1), ring_vertex(0, s)});
      for (int ring = 0; ring + 1 < 2 * kCapsuleRings; ++ring)
        indices.insert(indices.end(),
                       {ring_vertex(ring, s), ring_vertex(ring, s + 1), ring_vertex(ring + 1, s),
                        ring_vertex(ring, s + 1), ring_vertex(ring + 1, s + 1), ring_vertex(ring + 1, s)});
      indices.insert(indices.end(),
                     {ring_vertex(2 * kCapsuleRings - 1, s), ring_vertex(2 * kCapsuleRings - 1, s + 1), top});
    }
  }
};

// Joint positions in the bind pose: the rest offsets summed down the hierarchy.
std::vector<Vec3> bind_positions(const motion::Skeleton& skeleton) {
  const auto offsets = skeleton.offsets.accessor<double, 2>();
  std::vector<Vec3> positions(skeleton.num_joints(), Vec3{0, 0, 0});
  for (int j = 1; j < skeleton.num_joints(); ++j)
    positions[j] = positions[skeleton.parents[j]] + Vec3{offsets[j][0], offsets[j][1], offsets[j][2]};
  return positions;
}

BodyMesh make_body(const motion::Skeleton& skeleton, const std::vector<Vec3>& bind) {
  BodyMesh body;
  for (int j = 1; j < skeleton.num_joints(); ++j)
    body.add_capsule(bind[skeleton.parents[j]], bind[j], kBoneRadius[j], skeleton.parents[j]);
  const int head = 15;
  body.add_capsule(bind[head], bind[head] + kHeadTop, kHeadRadius, head);
  return body;
}

// Appends arrays to the model's one buffer, each in its own 4-byte-aligned buffer view.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  template <typename T>
  int add(const std::vector<T>& values, int component_type, int type, int target = 0) {
    auto& data = model_.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = values.size() * sizeof(T);
    view.target = target;
    const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
    data.insert(data.end(), bytes, bytes + view.byteLength);
    model_.bufferViews.push_back(view);

    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_.bufferViews.size()) - 1;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = values.size() / tinygltf::GetNumComponentsInType(type);
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  // Float data with its per-component bounds, which POSITION and animation inputs must carry.
  int add_with_bounds(const std::vector<float>& values, int type, int target = 0) {
    const int index = add(values, TINYGLTF_COMPONENT_TYPE_FLOAT, type, target);
    const int width = tinygltf::GetNumComponentsInType(type);
    auto& accessor = model_.accessors[index];
    accessor.minValues.assign(width, INFINITY);
    accessor.maxValues.assign(width, -INFINITY);
    for (size_t i = 0; i < values.size(); ++i) {
      accessor.minValues[i % width] = std::min<double>(accessor.minValues[i % width], values[i]);
      accessor.maxValues[i % width] = std::max<double>(accessor.maxValues[i % width], values[i]);
    }
    return index;
  }

 private:
  tinygltf::Model& model_;
};

std::vector<float> to_floats(const torch::Tensor& values) {
  const auto flat = values.to(torch::kFloat32).contiguous();
  return std::vector<float>(flat.data_ptr<float>(), flat.data_ptr<float>() + flat.numel());
}

// Quaternions (T, J, 4) in glTF's (x, y, z, w) order, each joint's sign chosen so that consecutive
// keys are on the same hemisphere and interpolation never takes the long way round.
torch::Tensor gltf_quaternions(const torch::Tensor& axis_angle) {
  const auto wxyz = motion::axis_angle_to_quaternion(axis_angle);
  const auto same_side = (wxyz.narrow(0, 1, wxyz.size(0) - 1) * wxyz.narrow(0, 0, wxyz.size(0) - 1)).sum(-1) >= 0;
  const auto flips = torch::cat({torch::ones_like(wxyz[0].select(-1, 0)).unsqueeze(0),
                                 torch::where(same_side, 1.0, -1.0).to(wxyz.dtype())})
                         .cumprod(0);
  const auto continuous = wxyz * flips.unsqueeze(-1);
  return torch::cat(
      {continuous.index({Slice(), Slice(), Slice(1, 4)}), continuous.index({Slice(), Slice(), Slice(0, 1)})}, -1);
}

struct SharedAccessors {
  int positions, normals, joints, weights, indices, inverse_binds, times;
};

SharedAccessors add_shared_data(BufferWriter& buffer, const BodyMesh& body, const std::vector<Vec3>& bind,
                                const GroupMotion& motion) {
  SharedAccessors shared{};
  shared.positions = buffer.add_with_bounds(body.positions, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  shared.normals =
      buffer.add(body.normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  shared.joints =
      buffer.add(body.joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  shared.weights =
      buffer.add(body.weights, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  shared.indices = buffer.add(body.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR,
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  std::vector<float> inverse_binds;  // column-major: a translation by -bind position
  for (const Vec3& p : bind)
    inverse_binds.insert(inverse_binds.end(),
                         {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-p[0]), float(-p[1]), float(-p[2]), 1});
  shared.inverse_binds = buffer.add(inverse_binds, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4);
  std::vector<float> times(motion.frames());
  for (int64_t t = 0; t < motion.frames(); ++t) times[t] = static_cast<float>(t / motion.fps);
  shared.times = buffer.add_with_bounds(times, TINYGLTF_TYPE_SCALAR);
  return shared;
}

void add_channel(tinygltf::Animation& animation, int input, int output, int node, const std::string& path) {
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

std::vector<double> doubles(const torch::Tensor& values) {
  const auto flat = values.to(torch::kFloat64).contiguous();
  return std::vector<double>(flat.data_ptr<double>(), flat.data_ptr<double>() + flat.numel());
}

// glTF colour factors are linear; the viewer's palette is sRGB (as CSS and three.js read it).
double srgb_to_linear(uint8_t value) {
  const double c = value / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// One dancer: a parent node named after the dancer, joint nodes posed at frame 0, the skin, the coloured body, and the animation channels.
class DancerBuilder {
 public:
  DancerBuilder(tinygltf::Model& model, BufferWriter& buffer, const SharedAccessors& shared)
      : model_(model), buffer_(buffer), shared_(shared), skeleton_(motion::smpl_skeleton()) {}

  void add(int64_t dancer, const motion::SmplMotion& yup, tinygltf::Animation& animation) {
    const std::string prefix = "dancer" + std::to_string(dancer);
    const auto quaternions = gltf_quaternions(yup.poses);  // (T, 24, 4)
    const int first_joint = add_joint_nodes(add_dancer_node(prefix), prefix, quaternions[0], yup.trans[0]);
    add_skinned_body(prefix, dancer, first_joint);
    add_channel(animation, shared_.times,
                buffer_.add(to_floats(yup.trans), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3), first_joint,
                "translation");
    for (int j = 0; j < skeleton_.num_joints(); ++j)
      add_channel(animation, shared_.times,
                  buffer_.add(to_floats(quaternions.select(1, j)), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4),
                  first_joint + j, "rotation");
  }

 private:
  // An untransformed scene root holding the dancer's skeleton: Blender's importer makes one
  // armature per such node (without it, every dancer's joints share the scene root and arrive as
  // one armature), and apps can pick a dancer by name.
  int add_dancer_node(const std::string& prefix) {
    tinygltf::Node node;
    node.name = prefix;
    model_.nodes.push_back(node);
    const int index = static_cast<int>(model_.nodes.size()) - 1;
    model_.scenes[0].nodes.push_back(index);
    return index;
  }

  // Returns the node index of joint 0; joint j's node is that plus j.
  int add_joint_nodes(int dancer_node, const std::string& prefix, const torch::Tensor& rotations,
                      const torch::Tensor& root) {
    const int first = static_cast<int>(model_.nodes.size());
    for (int j = 0; j < skeleton_.num_joints(); ++j) {
      tinygltf::Node node;
      node.name = prefix + "_" + skeleton_.names[j];
      node.translation = doubles(j == 0 ? root : skeleton_.offsets[j]);
      node.rotation = doubles(rotations[j]);
      model_.nodes.push_back(node);
      if (j > 0) model_.nodes[first + skeleton_.parents[j]].children.push_back(first + j);
    }
    model_.nodes[dancer_node].children.push_back(first);
    return first;
  }

  void add_skinned_body(const std::string& prefix, int64_t dancer, int first_joint) {
    tinygltf::Material material;
    material.name = prefix + "_colour";
    const viewer::Rgb colour = viewer::dancer_color(static_cast<int>(dancer));
    material.pbrMetallicRoughness.baseColorFactor = {srgb_to_linear(colour[0]), srgb_to_linear(colour[1]),
                                                     srgb_to_linear(colour[2]), 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    model_.materials.push_back(material);

    tinygltf::Primitive primitive;
    primitive.attributes = {{"POSITION", shared_.positions},
                            {"NORMAL", shared_.normals},
                            {"JOINTS_0", shared_.joints},
                            {"WEIGHTS_0", shared_.weights}};
    primitive.indices = shared_.indices;
    primitive.material = static_cast<int>(model_.materials.size()) - 1;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = prefix + "_body";
    mesh.primitives.push_back(primitive);
    model_.meshes.push_back(mesh);

    tinygltf::Skin skin;
    skin.name = prefix;
    skin.skeleton = first_joint;
    skin.inverseBindMatrices = shared_.inverse_binds;
    for (int j = 0; j < skeleton_.num_joints(); ++j) skin.joints.push_back(first_joint + j);
    model_.skins.push_back(skin);

    // A skinned mesh ignores its node's transform, so the node sits at the scene root untransformed.
    tinygltf::Node node;
    node.name = prefix + "_body";
    node.mesh = static_cast<int>(model_.meshes.size()) - 1;
    node.skin = static_cast<int>(model_.skins.size()) - 1;
    model_.nodes.push_back(node);
    model_.scenes[0].nodes.push_back(static_cast<int>(model_.nodes.size()) - 1);
  }

  tinygltf::Model& model_;
  BufferWriter& buffer_;
  const SharedAccessors& shared_;
  const motion::Skeleton& skeleton_;
};

tinygltf::Model group_model(const GroupMotion& motion) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Troupe";
  model.scenes.emplace_back();
  model.scenes[0].name = "troupe";
  model.defaultScene = 0;

  const motion::Skeleton& skeleton = motion::smpl_skeleton();
  const std::vector<Vec3> bind = bind_positions(skeleton);
  BufferWriter buffer(model);
  const SharedAccessors shared = add_shared_data(buffer, make_body(skeleton, bind), bind, motion);
  const motion::SmplMotion yup = motion::zup_to_yup(motion.smpl);
  tinygltf::Animation animation;
  animation.name = "dance";
  DancerBuilder builder(model, buffer, shared);
  for (int64_t c = 0; c < motion.dancers(); ++c) builder.add(c, {yup.poses[c], yup.trans[c]}, animation);
  model.animations.push_back(animation);
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);
  return model;
}

}  // namespace

void write_glb(const std::string& path, const GroupMotion& motion) {
  tinygltf::Model model = group_model(motion);
  tinygltf::TinyGLTF gltf;
  write_file_atomically(path, [&](std::ostream& out) {
    if (!gltf.WriteGltfSceneToStream(&model, out, false, true)) fail_file(path, "cannot serialize the glTF model");
  });
}

}  // namespace troupe::exporting
