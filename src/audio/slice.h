#pragma once
// Slicing as the official pipelines do it before any feature is computed (EDGE data/slice.py,
// TCDiff data/slice.py): the mono signal at its native rate is cut into windows of int(5·sr)
// samples every int(stride·sr) samples (only whole windows), and each window is stored as a
// 16-bit WAV, so features always see PCM16-quantised audio. Whole-file mode is one window
// spanning the file, quantised the same way, so both modes compute features identically.
#include <vector>

#include "audio/decode.h"

namespace troupe::audio {

constexpr double kSliceSeconds = 5.0;

// What soundfile's PCM_16 write and float read do to a sample (libsndfile 1.2, clipping on):
// floor(x·32768), clipped to [-32768, 32767], then divided by 32768.
float pcm16_round_trip(float x);

// Slicing by seconds: a window is int(window_seconds·sr) samples, windows start every
// int(stride_seconds·sr) samples, and only whole windows count (none if the audio is shorter).
// Throws Error for a window or stride under one sample.
size_t slice_count(const Audio& audio, double window_seconds, double stride_seconds);
// Window `index` (< slice_count), PCM16-quantised.
Audio slice_window(const Audio& audio, size_t index, double window_seconds, double stride_seconds);
// `count` samples from `first`, PCM16-quantised as a window is (within the audio; throws Error
// otherwise): generation's windows, which start wherever the motion needs them.
Audio slice_samples(const Audio& audio, size_t first, size_t count);
// Every window, as the reference scripts write them (kSliceSeconds windows there).
std::vector<Audio> slice_windows(const Audio& audio, double window_seconds, double stride_seconds);
Audio whole_file_slice(const Audio& audio);

}  // namespace troupe::audio
