#pragma once
// Small datasets in the AIOZ-GDance layout, written in a temporary folder per test.
#include <gtest/gtest.h>
#include <sndfile.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "data/aioz.h"

namespace troupe::testing {

namespace fs = std::filesystem;

// A fresh folder, removed when the test ends.
class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() / ("troupe_dataset_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string str() const { return path_.string(); }
  fs::path operator/(const std::string& rel) const { return path_ / rel; }

 private:
  fs::path path_;
};

using data::float32_array;

// Y-up motion of `dancers` dancers for `frames` frames: gentle joint swings and roots walking
// on circles 1.5 m apart, pelvis 0.9 m above the floor. Different `seed`s give other motions.
struct YupMotion {
  torch::Tensor poses;  // (P, T, 72)
  torch::Tensor trans;  // (P, T, 3)
};

inline YupMotion yup_motion(int64_t dancers, int64_t frames, double seed = 0) {
  const auto t = torch::arange(frames, torch::kFloat64).view({1, frames, 1}) / 30.0;
  const auto d = torch::arange(dancers, torch::kFloat64).view({dancers, 1, 1});
  const auto channel = torch::arange(72, torch::kFloat64).view({1, 1, 72});
  const auto poses = 0.3 * torch::sin(2.0 * t * (1 + 0.1 * channel) + d + seed);
  const auto angle = 0.5 * t.squeeze(2) + d.squeeze(2) + seed;  // (P, T)
  const auto x = 1.5 * d.squeeze(2) + 0.4 * torch::cos(angle);
  const auto z = 0.4 * torch::sin(angle);
  return {poses, torch::stack({x, torch::full_like(x, 0.9), z}, 2)};
}

inline void write_motion_pickle(const fs::path& path, const YupMotion& motion) {
  data::PickleItems items;
  items.emplace_back(data::PickleValue::str("smpl_poses"), float32_array(motion.poses));
  items.emplace_back(data::PickleValue::str("root_trans"), float32_array(motion.trans));
  items.emplace_back(data::PickleValue::str("smpl_betas"), float32_array(torch::zeros({motion.poses.size(0), 10})));
  fs::create_directories(path.parent_path());
  data::write_pickle(path.string(), data::PickleValue::dict(items));
}

// Clicks every half second on a low hum, mono 16-bit.
inline void write_click_wav(const fs::path& path, double seconds, int rate = 22050) {
  std::vector<float> x(static_cast<size_t>(seconds * rate));
  for (size_t i = 0; i < x.size(); ++i) {
    const double time = static_cast<double>(i) / rate, since_click = std::fmod(time, 0.5);
    x[i] = static_cast<float>(0.05 * std::sin(2 * M_PI * 110 * time) +
                              (since_click < 0.03 ? 0.6 * std::sin(2 * M_PI * 1000 * time) * (1 - since_click / 0.03) : 0));
  }
  fs::create_directories(path.parent_path());
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* file = sf_open(path.string().c_str(), SFM_WRITE, &info);
  ASSERT_NE(file, nullptr) << path;
  sf_write_float(file, x.data(), static_cast<sf_count_t>(x.size()));
  sf_close(file);
}

// One sequence of the layout: motion pickle and music of the same length.
inline void write_sequence(const fs::path& root, const std::string& name, int64_t dancers, int64_t frames,
                           double seed = 0, const std::string& music_folder = "musics") {
  write_motion_pickle(root / "motions_smpl" / (name + ".pkl"), yup_motion(dancers, frames, seed));
  write_click_wav(root / music_folder / (name + ".wav"), static_cast<double>(frames) / 30.0);
}

inline void write_split(const fs::path& root, const std::string& split, const std::vector<std::string>& names) {
  std::ofstream out(root / (split + "_split_sequence_names.txt"));
  for (const auto& name : names) out << name << "\n";
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace troupe::testing
