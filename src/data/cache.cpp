#include "data/cache.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/checksum.h"
#include "core/error.h"
#include "motion/representation.h"

namespace troupe::data {

namespace fs = std::filesystem;
using nlohmann::json;

int64_t music_dim(audio::FeatureSet features) {
  return features == audio::FeatureSet::kEdge35 ? static_cast<int64_t>(audio::kEdgeDims)
                                                : 2 * static_cast<int64_t>(audio::kBailandoDims);
}

void CacheOptions::validate() const {
  if (pad_to < 0) {
    throw Error("pad_to must be a dancer count (at least 1), or 0 for no padding; got " + std::to_string(pad_to));
  }
  for (const int64_t count : dancer_counts) {
    if (pad_to > 0 && count > pad_to) {
      throw Error("dancer count " + std::to_string(count) + " is kept but cannot be padded to " +
                  std::to_string(pad_to) + " dancers: pad to at least the largest count kept");
    }
  }
}

int64_t CachedSequence::real_dancers() const {
  return static_cast<int64_t>(std::count(present.begin(), present.end(), true));
}

std::string motion_file_name(const std::string& split) { return split + ".motion.f32"; }
std::string music_file_name(const std::string& split) { return split + ".music.f32"; }

namespace {

std::string feature_set_name(audio::FeatureSet set) {
  return set == audio::FeatureSet::kEdge35 ? "edge35" : "bailando438";
}

json sequence_json(const CachedSequence& s) {
  return {{"name", s.name},     {"dancers", s.dancers},          {"present", s.present},
          {"frames", s.frames}, {"motion_offset", s.motion_offset}, {"starts", s.starts},
          {"first_window", s.first_window}};
}

// A mask the rest of Troupe can rely on: one entry per stored dancer, the real ones (at least
// one) first.
void check_present(const CachedSequence& s, const std::string& source) {
  const bool real_first = std::is_partitioned(s.present.begin(), s.present.end(), [](bool p) { return p; });
  if (static_cast<int64_t>(s.present.size()) != s.dancers || s.real_dancers() < 1 || !real_first) {
    fail_file(source, "sequence " + s.name + " has a malformed dancer mask; re-run `troupe data prepare`");
  }
}

CachedSequence sequence_from(const json& j) {
  CachedSequence s;
  s.name = j.at("name").get<std::string>();
  s.dancers = j.at("dancers").get<int64_t>();
  s.present = j.at("present").get<std::vector<bool>>();
  s.frames = j.at("frames").get<int64_t>();
  s.motion_offset = j.at("motion_offset").get<int64_t>();
  s.starts = j.at("starts").get<std::vector<int64_t>>();
  s.first_window = j.at("first_window").get<int64_t>();
  return s;
}

}  // namespace

std::string manifest_json(const CacheManifest& m) {
  json splits = json::object();
  for (const auto& [name, split] : m.splits) {
    json sequences = json::array();
    for (const auto& s : split.sequences) sequences.push_back(sequence_json(s));
    splits[name] = {{"windows", split.windows},
                    {"motion_floats", split.motion_floats},
                    {"music_floats", split.music_floats},
                    {"motion_checksum", split.motion_checksum},
                    {"music_checksum", split.music_checksum},
                    {"sequences", sequences}};
  }
  json skipped = json::array();
  for (const auto& [name, why] : m.skipped) skipped.push_back({{"sequence", name}, {"reason", why}});
  const json j = {{"format", kCacheFormatName},
                  {"version", kCacheFormatVersion},
                  {"options",
                   {{"window", m.options.window},
                    {"stride", m.options.stride},
                    {"features", feature_set_name(m.options.features)},
                    {"music_dim", music_dim(m.options.features)},
                    {"dancer_counts", m.options.dancer_counts},
                    {"pad_to", m.options.pad_to}}},
                  {"source", {{"root", m.source_root}, {"fingerprint", m.fingerprint}}},
                  {"splits", splits},
                  {"skipped", skipped}};
  return j.dump(1);
}

CacheManifest parse_manifest(const std::string& text, const std::string& source) {
  try {
    const json j = json::parse(text);
    if (j.at("format") != kCacheFormatName) fail_file(source, "not a Troupe dataset cache manifest");
    const int version = j.at("version").get<int>();
    if (version != kCacheFormatVersion) {
      fail_file(source, "cache format version " + std::to_string(version) + ", this build reads version " +
                            std::to_string(kCacheFormatVersion) + "; re-run `troupe data prepare`");
    }
    CacheManifest m;
    const json& options = j.at("options");
    m.options.window = options.at("window").get<int64_t>();
    m.options.stride = options.at("stride").get<int64_t>();
    m.options.features = audio::parse_feature_set(options.at("features").get<std::string>());
    m.options.dancer_counts = options.at("dancer_counts").get<std::vector<int64_t>>();
    m.options.pad_to = options.at("pad_to").get<int64_t>();
    m.source_root = j.at("source").at("root").get<std::string>();
    m.fingerprint = j.at("source").at("fingerprint").get<std::string>();
    for (const auto& [name, s] : j.at("splits").items()) {
      CachedSplit split;
      split.windows = s.at("windows").get<int64_t>();
      split.motion_floats = s.at("motion_floats").get<int64_t>();
      split.music_floats = s.at("music_floats").get<int64_t>();
      split.motion_checksum = s.at("motion_checksum").get<std::string>();
      split.music_checksum = s.at("music_checksum").get<std::string>();
      for (const auto& sequence : s.at("sequences")) {
        split.sequences.push_back(sequence_from(sequence));
        check_present(split.sequences.back(), source);
      }
      m.splits[name] = split;
    }
    for (const auto& skip : j.at("skipped")) {
      m.skipped.emplace_back(skip.at("sequence").get<std::string>(), skip.at("reason").get<std::string>());
    }
    return m;
  } catch (const json::exception& e) {
    fail_file(source, std::string("malformed cache manifest (") + e.what() + "); re-run `troupe data prepare`");
  }
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_file(path, "cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void expect_floats(const MappedFile& file, int64_t floats, const std::string& path) {
  if (file.size() != static_cast<size_t>(floats) * sizeof(float)) {
    fail_file(path, "holds " + std::to_string(file.size()) + " bytes, the manifest says " +
                        std::to_string(floats * static_cast<int64_t>(sizeof(float))) +
                        "; the cache is damaged, re-run `troupe data prepare`");
  }
}

std::string checksum_of(const MappedFile& file) { return Fnv1a64().add(file.data(), file.size()).hex(); }

}  // namespace

DatasetCache DatasetCache::open(const std::string& dir) {
  const std::string manifest_path = (fs::path(dir) / "manifest.json").string();
  if (!fs::is_regular_file(manifest_path)) fail_file(dir, "not a prepared dataset (no manifest.json); run `troupe data prepare`");
  DatasetCache cache;
  cache.dir_ = dir;
  cache.manifest_ = parse_manifest(read_text(manifest_path), manifest_path);
  cache.normalizer_ = motion::Normalizer::load((fs::path(dir) / "normalizer.pt").string());
  for (const auto& [name, split] : cache.manifest_.splits) {
    const std::string motion_path = (fs::path(dir) / motion_file_name(name)).string();
    const std::string music_path = (fs::path(dir) / music_file_name(name)).string();
    MappedSplit files{MappedFile(motion_path), MappedFile(music_path)};
    expect_floats(files.motion, split.motion_floats, motion_path);
    expect_floats(files.music, split.music_floats, music_path);
    cache.files_.emplace(name, std::move(files));
  }
  return cache;
}

void DatasetCache::verify() const {
  for (const auto& [name, split] : manifest_.splits) {
    const MappedSplit& files = files_.at(name);
    if (checksum_of(files.motion) != split.motion_checksum || checksum_of(files.music) != split.music_checksum) {
      fail_file((fs::path(dir_) / name).string() + ".*.f32",
                "checksum differs from the manifest; the cache is damaged, re-run `troupe data prepare`");
    }
  }
}

const CachedSplit& DatasetCache::split(const std::string& name) const {
  const auto it = manifest_.splits.find(name);
  if (it == manifest_.splits.end()) fail_file(dir_, "has no " + name + " split");
  return it->second;
}

std::vector<int64_t> DatasetCache::windows_with_dancers(const std::string& split_name, int64_t dancers) const {
  std::vector<int64_t> windows;
  for (const auto& s : split(split_name).sequences) {
    if (s.dancers != dancers) continue;
    for (size_t k = 0; k < s.starts.size(); ++k) windows.push_back(s.first_window + static_cast<int64_t>(k));
  }
  return windows;
}

std::vector<int64_t> DatasetCache::dancer_counts(const std::string& split_name) const {
  std::set<int64_t> counts;
  for (const auto& s : split(split_name).sequences) counts.insert(s.dancers);
  return {counts.begin(), counts.end()};
}

const CachedSequence& DatasetCache::sequence_of(const CachedSplit& split, int64_t window) const {
  // Sequences are stored in window order, so the owner is the last one starting at or before it.
  const auto it = std::upper_bound(split.sequences.begin(), split.sequences.end(), window,
                                   [](int64_t w, const CachedSequence& s) { return w < s.first_window; });
  if (window < 0 || window >= split.windows || it == split.sequences.begin()) {
    throw Error("window " + std::to_string(window) + " is outside the split's " + std::to_string(split.windows));
  }
  return *std::prev(it);
}

namespace {

torch::Tensor mapped_floats(const MappedFile& file, int64_t offset, std::vector<int64_t> shape) {
  auto* base = static_cast<float*>(const_cast<void*>(file.data())) + offset;  // read-only: only ever copied from
  return torch::from_blob(base, shape, torch::kFloat32);
}

torch::Tensor present_mask(const CachedSequence& sequence) {  // (dancers,) bool
  const std::vector<uint8_t> flags(sequence.present.begin(), sequence.present.end());
  return torch::tensor(flags, torch::kUInt8).to(torch::kBool);
}

}  // namespace

WindowBatch DatasetCache::batch(const std::string& split_name, const std::vector<int64_t>& windows) const {
  const CachedSplit& s = split(split_name);
  const MappedSplit& files = files_.at(split_name);
  const int64_t window = manifest_.options.window, dim = music_dim(manifest_.options.features);
  std::vector<torch::Tensor> motion, music, present;
  for (const int64_t w : windows) {
    const CachedSequence& sequence = sequence_of(s, w);
    if (!motion.empty() && sequence.dancers != motion.front().size(0)) {
      throw Error("a batch mixes windows of " + std::to_string(motion.front().size(0)) + " and " +
                  std::to_string(sequence.dancers) + " dancers");
    }
    const int64_t start = sequence.starts[static_cast<size_t>(w - sequence.first_window)];
    const auto whole = mapped_floats(files.motion, sequence.motion_offset,
                                     {sequence.dancers, sequence.frames, motion::kFrameDim});
    motion.push_back(whole.narrow(1, start, window));
    music.push_back(mapped_floats(files.music, w * window * dim, {window, dim}));
    present.push_back(present_mask(sequence));
  }
  return {torch::stack(motion), torch::stack(music), torch::stack(present)};  // stack copies out of the mapping
}

torch::Tensor DatasetCache::sequence_motion(const std::string& split_name, size_t sequence) const {
  const CachedSequence& s = split(split_name).sequences.at(sequence);
  // The real dancers come first (check_present), so dropping the padding is a narrow.
  return mapped_floats(files_.at(split_name).motion, s.motion_offset, {s.dancers, s.frames, motion::kFrameDim})
      .narrow(0, 0, s.real_dancers())
      .clone();
}

}  // namespace troupe::data
