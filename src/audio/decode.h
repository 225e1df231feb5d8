#pragma once
// Reading music files the way librosa.load does with soundfile underneath: libsndfile decodes
// (WAV, FLAC, OGG/Vorbis, Opus, MP3, ...), integer PCM is scaled by 1/32768, and every channel
// is averaged into one mono float32 signal before anything else happens.
#include <string>
#include <vector>

namespace troupe::audio {

struct Audio {
  std::vector<float> samples;  // mono
  int sample_rate = 0;
};

// Throws troupe::Error naming `path` if the file cannot be decoded, holds no samples, or holds
// non-finite samples (a NaN would otherwise poison every feature of its slice silently).
Audio decode_file(const std::string& path);

}  // namespace troupe::audio
