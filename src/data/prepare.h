#pragma once
// `troupe data prepare`: from a dataset in the AIOZ-GDance layout to a cache (data/cache.h).
//
// Per sequence: read the motion (Z-up), check it against its music, cut training windows of L
// frames every `stride` frames exactly as the official slicing does (audio windows of
// int(L/30·sr) samples every int(stride/30·sr) samples, motion windows while both exist),
// encode the 151-d motion and compute each window's music features from its PCM16 slice. Then
// fit the Normalizer on the training split and write the cache.
//
// Each finished sequence is kept in CACHE.partial/ until the cache is complete, so an
// interrupted run resumes where it stopped; the finished cache replaces the old one in one
// rename, so a failed run never leaves a half cache.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "audio/decode.h"
#include "data/cache.h"

namespace troupe::data {

// Music and motion of one sequence may differ in length by this much (AIOZ cuts both from the
// same video); more means the wrong file or a broken export.
constexpr double kMaxMusicMotionMismatchSeconds = 1.0;

// Start frames of the training windows of a sequence with `motion_frames` frames whose music
// yields `audio_windows` slices: k·stride for every k below audio_windows whose window fits.
std::vector<int64_t> window_starts(int64_t motion_frames, size_t audio_windows, const CacheOptions& options);

// The music of one window as training sees it, (window, music_dim) row-major: the features of
// its PCM16 slice (audio/features.h slice_features), edge35 rows or bailando438 pairs, first L
// rows. Generation computes its windows' music with this too. Errors name `source`.
std::vector<float> window_music_features(const audio::Audio& slice, const CacheOptions& options,
                                         const std::string& source);

// `tensor` with its dancer dimension `dancer_dim` padded to `count` with copies of dancer 0,
// as a padded cache stores its padding dancers (data/cache.h CachedSequence); unchanged when it
// already holds `count` or more. Generation pads the same way.
torch::Tensor pad_dancers(const torch::Tensor& tensor, int64_t count, int64_t dancer_dim = 0);

struct PrepareOptions {
  CacheOptions cache;
  int threads = 1;
  bool skip_bad = false;  // report and skip unreadable or inconsistent sequences instead of failing
  // Called after each sequence with (done, total); from worker threads, one call at a time.
  std::function<void(size_t, size_t)> progress;
};

struct PrepareReport {
  bool up_to_date = false;  // the cache already matched the data and options; nothing was done
  size_t sequences = 0, resumed = 0, filtered = 0;  // kept, reused from a partial run, other dancer counts
  // (sequence, why): bad sequences with skip_bad, and those with more dancers than pad_to.
  std::vector<std::pair<std::string, std::string>> skipped;
  std::map<std::string, int64_t> windows;  // per split
  std::vector<std::string> warnings;       // the dataset's (DatasetLayout::warnings)
};

// Throws Error naming the sequence's file on bad data (unless skip_bad), naming `cache_dir`
// when it cannot be written, and for options CacheOptions::validate refuses. With pad_to, every
// kept sequence is stored with pad_to dancers (data/cache.h CachedSequence). The training split
// is "train", or "all" when the dataset has no split lists; the normalizer is fitted on its real
// dancers.
PrepareReport prepare_dataset(const std::string& root, const std::string& cache_dir, const PrepareOptions& options);

// The fingerprint prepare_dataset compares with an existing cache's.
std::string dataset_fingerprint(const std::string& root, const CacheOptions& options);

}  // namespace troupe::data
