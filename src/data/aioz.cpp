#include "data/aioz.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/input.h"
#include "data/pickle.h"
#include "motion/up_axis.h"

namespace troupe::data {

const std::vector<std::string> kMotionFolderNames = {"motions_smpl", "motions"};
const std::vector<std::string> kMusicFolderNames = {"musics", "musics438", "music", "wavs"};

namespace fs = std::filesystem;

namespace {

constexpr const char* kSplits[] = {"train", "val", "test"};
constexpr const char* kSingleSplitFile = "split_sequence_names.txt";
const char* const kMusicExtensions[] = {".wav", ".flac", ".ogg", ".mp3"};

std::string first_existing_folder(const fs::path& root, const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (fs::is_directory(root / name)) return (root / name).string();
  }
  return "";
}

// Names listed one per line; blank lines are skipped and a trailing ".pkl" is tolerated.
std::vector<std::string> read_split_list(const fs::path& path) {
  std::ifstream in(path);
  if (!in) fail_file(path.string(), "cannot read the split list");
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    line.erase(std::remove_if(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); }), line.end());
    if (line.size() > 4 && line.compare(line.size() - 4, 4, ".pkl") == 0) line.resize(line.size() - 4);
    if (!line.empty()) names.push_back(line);
  }
  return names;
}

void assign_split(std::map<std::string, std::string>& split_of, const std::vector<std::string>& names,
                  const std::string& split, const fs::path& list) {
  for (const auto& name : names) {
    const auto [it, inserted] = split_of.emplace(name, split);
    if (!inserted && it->second != split) {
      fail_file(list.string(), "sequence " + clip(name, kQuoteChars) + " is also in the " + it->second + " split");
    }
  }
}

// Names a split list gives that no motion file has: a typo, a missing file, or a path such as
// ../../outside (names are only ever matched against the motion folder's files, never opened).
// One warning per list, quoting the first few.
void warn_unmatched(const fs::path& list, const std::vector<std::string>& names, const std::set<std::string>& present,
                    const std::string& motion_dir, std::vector<std::string>& warnings) {
  constexpr size_t kShown = 3;
  std::vector<std::string> missing;
  bool path_like = false;
  for (const auto& name : names) {
    if (present.count(name)) continue;
    missing.push_back(name);
    path_like = path_like || name.find_first_of("/\\") != std::string::npos || name == "." || name == "..";
  }
  if (missing.empty()) return;
  std::string shown;
  for (size_t i = 0; i < std::min(missing.size(), kShown); ++i) shown += (i ? ", " : "") + quote(missing[i]);
  if (missing.size() > kShown) shown += " and " + std::to_string(missing.size() - kShown) + " more";
  warnings.push_back(list.string() + ": " + std::to_string(missing.size()) + " of its " + std::to_string(names.size()) +
                     " sequences have no motion file in " + motion_dir + " and are left out: " + shown +
                     (path_like ? " (names are file names without .pkl, not paths)" : ""));
}

std::string music_file_for(const std::string& music_dir, const std::string& name) {
  if (music_dir.empty()) return "";
  for (const char* extension : kMusicExtensions) {
    const fs::path path = fs::path(music_dir) / (name + extension);
    if (fs::is_regular_file(path)) return path.string();
  }
  return "";
}

}  // namespace

DatasetLayout scan_dataset(const std::string& root) {
  if (!fs::is_directory(root)) fail_file(root, "not a directory");
  DatasetLayout layout;
  layout.root = root;
  layout.motion_dir = first_existing_folder(root, kMotionFolderNames);
  if (layout.motion_dir.empty()) fail_file(root, "no motion folder (expected motions_smpl/ or motions/)");
  layout.music_dir = first_existing_folder(root, kMusicFolderNames);

  std::map<std::string, std::string> split_of;
  std::vector<std::pair<fs::path, std::vector<std::string>>> lists;
  for (const char* split : kSplits) {
    const fs::path list = fs::path(root) / (std::string(split) + "_split_sequence_names.txt");
    if (!fs::is_regular_file(list)) continue;
    lists.emplace_back(list, read_split_list(list));
    assign_split(split_of, lists.back().second, split, list);
    layout.split_files.push_back(list.string());
  }
  const fs::path single = fs::path(root) / kSingleSplitFile;
  if (layout.split_files.empty() && fs::is_regular_file(single)) {
    lists.emplace_back(single, read_split_list(single));
    assign_split(split_of, lists.back().second, "all", single);
    layout.split_files.push_back(single.string());
  }

  for (const auto& entry : fs::directory_iterator(layout.motion_dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".pkl") continue;
    SequenceFiles files;
    files.name = entry.path().stem().string();
    const auto split = split_of.find(files.name);
    files.split = layout.split_files.empty() ? "all" : split == split_of.end() ? "unsplit" : split->second;
    files.motion_path = entry.path().string();
    files.music_path = music_file_for(layout.music_dir, files.name);
    layout.sequences.push_back(files);
  }
  std::sort(layout.sequences.begin(), layout.sequences.end(),
            [](const SequenceFiles& a, const SequenceFiles& b) { return a.name < b.name; });
  std::set<std::string> present;
  for (const auto& files : layout.sequences) present.insert(files.name);
  for (const auto& [list, names] : lists) warn_unmatched(list, names, present, layout.motion_dir, layout.warnings);
  return layout;
}

namespace {

const PickleValue& first_key(const PickleValue& dict, std::initializer_list<const char*> keys, const std::string& path) {
  for (const char* key : keys) {
    if (const PickleValue* value = dict.find(key)) return *value;
  }
  std::string names;
  for (const char* key : keys) names += std::string(names.empty() ? "" : " or ") + key;
  fail_file(path, "no " + names + " key");
}

// An array (P, T, width) as float64, or (T, width) read as one dancer.
torch::Tensor per_dancer_array(const PickleValue& value, const std::string& key, int64_t width,
                               const std::string& path) {
  if (value.type() != PickleValue::Type::kArray) {
    fail_file(path, key + " is a " + type_name(value.type()) + ", expected an array");
  }
  const NpyArray& array = value.as_array();
  const auto& shape = array.shape;
  const bool fits = (shape.size() == 3 || shape.size() == 2) && static_cast<int64_t>(shape.back()) == width;
  if (!fits) {
    fail_file(path, key + " has shape " + shape_text(shape) + ", expected (dancers, frames, " + std::to_string(width) + ")");
  }
  auto tensor = torch::tensor(array.data, torch::kFloat64);
  const int64_t dancers = shape.size() == 3 ? static_cast<int64_t>(shape[0]) : 1;
  tensor = tensor.reshape({dancers, static_cast<int64_t>(shape[shape.size() - 2]), width});
  if (!torch::isfinite(tensor).all().item<bool>()) fail_file(path, key + " holds NaN or infinite values");
  return tensor;
}

struct RawArrays {
  torch::Tensor poses;  // (P, T, 72)
  torch::Tensor trans;  // (P, T, 3)
};

RawArrays read_raw_arrays(const std::string& path) {
  const PickleValue root = read_pickle(path);
  if (root.type() != PickleValue::Type::kDict) fail_file(path, std::string("holds a ") + type_name(root.type()) + ", expected a dict");
  const PickleValue& poses_value = first_key(root, {"smpl_poses", "q"}, path);
  RawArrays raw;
  const bool without_root = poses_value.type() == PickleValue::Type::kArray && !poses_value.as_array().shape.empty() &&
                            poses_value.as_array().shape.back() == 69;
  if (without_root) {
    const PickleValue* orients = root.find("smpl_orients");
    if (!orients) fail_file(path, "smpl_poses has 69 values per frame but there is no smpl_orients key");
    raw.poses = torch::cat({per_dancer_array(*orients, "smpl_orients", 3, path),
                            per_dancer_array(poses_value, "smpl_poses", 69, path)}, 2);
  } else {
    raw.poses = per_dancer_array(poses_value, "smpl_poses", 72, path);
  }
  raw.trans = per_dancer_array(first_key(root, {"root_trans", "pos"}, path), "root_trans", 3, path);
  if (raw.poses.size(0) != raw.trans.size(0) || raw.poses.size(1) != raw.trans.size(1)) {
    std::ostringstream problem;
    problem << "smpl_poses has " << raw.poses.size(0) << " dancers x " << raw.poses.size(1) << " frames but root_trans has "
            << raw.trans.size(0) << " x " << raw.trans.size(1);
    fail_file(path, problem.str());
  }
  if (raw.poses.size(0) == 0 || raw.poses.size(1) == 0) fail_file(path, "holds no dancers or no frames");
  return raw;
}

}  // namespace

GroupSequence read_sequence(const std::string& motion_path, const std::string& name) {
  const RawArrays raw = read_raw_arrays(motion_path);
  const motion::SmplMotion yup{raw.poses.reshape({raw.poses.size(0), raw.poses.size(1), 24, 3}), raw.trans};
  return GroupSequence{name, motion::yup_to_zup(yup)};
}

PickleValue float32_array(const torch::Tensor& tensor) {
  NpyArray array;
  for (const auto size : tensor.sizes()) array.shape.push_back(static_cast<size_t>(size));
  const auto flat = tensor.to(torch::kFloat64).contiguous();
  array.data.assign(flat.data_ptr<double>(), flat.data_ptr<double>() + flat.numel());
  array.dtype = "<f4";
  return PickleValue::array(array);
}

SequenceSize read_sequence_size(const std::string& motion_path) {
  const RawArrays raw = read_raw_arrays(motion_path);
  return SequenceSize{raw.poses.size(0), raw.poses.size(1)};
}

}  // namespace troupe::data
