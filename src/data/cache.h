#pragma once
// The prepared training data (`troupe data prepare`): one directory
//
//   manifest.json          format version, options, source fingerprint, per-split tables
//   normalizer.pt          the Normalizer fitted once on the training split (motion/normalizer.h)
//   <split>.motion.f32     each sequence once, (dancers, frames, 151) float32, un-normalized;
//                          with pad_to, every sequence holds pad_to dancers (see CachedSequence)
//   <split>.music.f32      each training window's music features, (window, music_dim) float32
//
// Motion is stored once per sequence and windows are (sequence, start) pairs, so overlapping
// windows cost nothing; music is stored per window because features are computed per slice,
// as training and generation both see them. The binaries are memory-mapped when read.
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "audio/features.h"
#include "core/mapped_file.h"
#include "motion/normalizer.h"

namespace troupe::data {

// 2: per-sequence dancer masks and the pad_to option (version 1 caches are refused as stale).
constexpr int kCacheFormatVersion = 2;
constexpr const char* kCacheFormatName = "troupe-dataset-cache";

// What a cache was prepared with; part of its fingerprint.
struct CacheOptions {
  int64_t window = 120;  // L motion frames per training window (the paper; the official code uses 150)
  int64_t stride = 15;   // frames between window starts (0.5 s, as the official slicing)
  audio::FeatureSet features = audio::FeatureSet::kEdge35;
  std::vector<int64_t> dancer_counts;  // sequences with these counts are kept; empty keeps every count
  // 0: each sequence keeps its own dancer count. C > 0: sequences of fewer dancers are padded
  // to C (so that every batch holds C dancers, as a fixed-count model needs); sequences of more
  // are skipped, with the reason in the manifest's `skipped`.
  int64_t pad_to = 0;

  // Throws Error for a negative pad_to, or a kept dancer count that pad_to can never hold.
  void validate() const;
};

// Per-window music width: 35 (edge35) or 876 (bailando438, packed 2:1 to motion frames).
int64_t music_dim(audio::FeatureSet features);

// A sequence's stored dancers: its real ones first, then (with pad_to) padding dancers, each a
// copy of dancer 0's motion, so that padding is valid motion (finite through FK, inside the
// normalizer's range) but is marked absent: training and validation ignore it (docs/data.md).
struct CachedSequence {
  std::string name;
  int64_t dancers = 0;        // stored, padding included
  std::vector<bool> present;  // (dancers,) true for the real ones, which come first
  int64_t frames = 0;         // frames stored (those some window covers)
  int64_t motion_offset = 0;  // in floats, into <split>.motion.f32
  std::vector<int64_t> starts;  // window start frames
  int64_t first_window = 0;     // index of its first window in the split

  int64_t real_dancers() const;
};

struct CachedSplit {
  std::vector<CachedSequence> sequences;
  int64_t windows = 0;
  int64_t motion_floats = 0, music_floats = 0;
  std::string motion_checksum, music_checksum;  // FNV-1a of the files' bytes
};

struct CacheManifest {
  CacheOptions options;
  std::string source_root;
  std::string fingerprint;  // of the options and every source file's name, size and time
  std::map<std::string, CachedSplit> splits;
  std::vector<std::pair<std::string, std::string>> skipped;  // (sequence, why)
};

std::string manifest_json(const CacheManifest& manifest);
// Throws Error naming `source` when the text is not a manifest of this format version.
CacheManifest parse_manifest(const std::string& text, const std::string& source);

std::string motion_file_name(const std::string& split);
std::string music_file_name(const std::string& split);

// A batch of training windows, all with the same (stored) dancer count.
struct WindowBatch {
  torch::Tensor motion;   // (B, C, L, 151) float32, un-normalized
  torch::Tensor music;    // (B, L, music_dim) float32
  torch::Tensor present;  // (B, C) bool: false for padding dancers (all true without pad_to)
};

// A prepared cache opened for reading. Opening checks the format version and the binaries'
// sizes; verify() also checks their checksums (it reads every byte).
class DatasetCache {
 public:
  // Throws Error naming `dir` (and saying to re-run `troupe data prepare`) when it is missing,
  // of another format version, or its files do not match the manifest.
  static DatasetCache open(const std::string& dir);
  void verify() const;

  const CacheManifest& manifest() const { return manifest_; }
  const motion::Normalizer& normalizer() const { return normalizer_; }
  bool has_split(const std::string& split) const { return manifest_.splits.count(split) > 0; }
  const CachedSplit& split(const std::string& name) const;

  // Window indices of a split whose sequences have `dancers` stored dancers (padding included).
  std::vector<int64_t> windows_with_dancers(const std::string& split, int64_t dancers) const;
  // Stored dancer counts of a split, ascending: {pad_to} for a padded cache.
  std::vector<int64_t> dancer_counts(const std::string& split) const;
  // Copies windows (all of one dancer count) out of the mapped files.
  WindowBatch batch(const std::string& split, const std::vector<int64_t>& windows) const;
  // A whole sequence's motion (P, frames, 151) float32, its P real dancers only.
  torch::Tensor sequence_motion(const std::string& split, size_t sequence) const;

 private:
  struct MappedSplit {
    MappedFile motion, music;
  };
  const CachedSequence& sequence_of(const CachedSplit& split, int64_t window) const;

  std::string dir_;
  CacheManifest manifest_;
  motion::Normalizer normalizer_;
  std::map<std::string, MappedSplit> files_;
};

}  // namespace troupe::data
