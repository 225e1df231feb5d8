// Writes the synthetic generation outputs the browser test opens (viewer_page_test.mjs):
//   OUT/circles: 3 dancers walking circles for 90 frames, with a 3 s sine tone as music.wav;
//   OUT/close:   2 dancers standing 0.3 m apart (under the 0.5 m threshold), no music.
// The motion goes through the real path: SMPL poses -> FK + contacts -> motion.npz.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "audio/wav_write.h"
#include "export/motion_file.h"
#include "motion/up_axis.h"

namespace {
namespace fs = std::filesystem;
using troupe::motion::SmplMotion;

constexpr double kFps = 30.0;
constexpr double kPi = 3.14159265358979323846;
constexpr int kLeftHip = 1, kRightHip = 2, kLeftKnee = 4, kRightKnee = 5, kLeftShoulder = 16, kRightShoulder = 17;
constexpr double kPelvisHeight = 0.956;  // the rest-pose SMPL toes lie this far below the pelvis (Y-up, m)

// Y-up SMPL motion of `dancers` dancers over `frames` frames; `place` sets each frame's root
// (x, z) on SMPL's floor and facing (yaw about Y), `stride` scales the walking leg swing.
template <typename Place>
SmplMotion yup_motion(int dancers, int frames, double stride, Place place) {
  SmplMotion m{torch::zeros({dancers, frames, 24, 3}, torch::kFloat64),
               torch::zeros({dancers, frames, 3}, torch::kFloat64)};
  auto poses = m.poses.accessor<double, 4>();
  auto trans = m.trans.accessor<double, 3>();
  for (int c = 0; c < dancers; ++c)
    for (int t = 0; t < frames; ++t) {
      double x = 0, z = 0, yaw = 0;
      place(c, t, x, z, yaw);
      trans[c][t][0] = x, trans[c][t][1] = kPelvisHeight, trans[c][t][2] = z;
      poses[c][t][0][1] = yaw;
      const double swing = stride * std::sin(2 * kPi * t / kFps * 1.5);  // 1.5 steps per second
      poses[c][t][kLeftHip][0] = swing, poses[c][t][kRightHip][0] = -swing;
      poses[c][t][kLeftKnee][0] = std::max(0.0, -swing), poses[c][t][kRightKnee][0] = std::max(0.0, swing);
      poses[c][t][kLeftShoulder][2] = -1.2, poses[c][t][kRightShoulder][2] = 1.2;  // arms down
    }
  return m;
}

void write_output(const fs::path& dir, const SmplMotion& yup) {
  fs::create_directories(dir);
  const auto motion = troupe::exporting::group_motion_from_smpl(troupe::motion::yup_to_zup(yup), kFps);
  troupe::exporting::write_group_motion((dir / "motion.npz").string(), motion);
}

void write_circles(const fs::path& dir) {
  const int dancers = 3, frames = 90;
  const double radius = 1.5;
  write_output(dir, yup_motion(dancers, frames, 0.4, [&](int c, int t, double& x, double& z, double& yaw) {
    const double angle = 2 * kPi * (double(c) / dancers + double(t) / frames);
    x = radius * std::cos(angle), z = radius * std::sin(angle);
    yaw = -angle;  // SMPL faces +z; face along the circle
  }));
  std::vector<float> tone(static_cast<size_t>(3 * 22050));
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.2f * static_cast<float>(std::sin(2 * kPi * 440.0 * i / 22050));
  troupe::audio::write_wav_pcm16((dir / "music.wav").string(), tone, 22050);
}

void write_close_pair(const fs::path& dir) {
  write_output(dir, yup_motion(2, 30, 0.0, [](int c, int, double& x, double& z, double& yaw) {
    x = c == 0 ? -0.15 : 0.15, z = 0, yaw = 0;
  }));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: troupe_viewer_fixture OUT_DIR\n";
    return 2;
  }
  try {
    write_circles(fs::path(argv[1]) / "circles");
    write_close_pair(fs::path(argv[1]) / "close");
  } catch (const std::exception& e) {
    std::cerr << "troupe_viewer_fixture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
