#include "audio/decode.h"

#include <sndfile.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "core/error.h"

namespace troupe::audio {

namespace {

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

// Reads until the decoder stops (MP3 and some truncated files report a frame count that is only
// an estimate), averaging each chunk's channels at once so that a long multichannel file never
// sits in memory interleaved.
std::vector<float> read_mono(SNDFILE* file, int channels, const std::string& path) {
  constexpr sf_count_t kChunkFrames = 65536;
  std::vector<float> mono;
  std::vector<float> chunk(static_cast<size_t>(kChunkFrames) * channels);
  for (;;) {
    const sf_count_t got = sf_readf_float(file, chunk.data(), kChunkFrames);
    if (got <= 0) break;
    for (sf_count_t i = 0; i < got; ++i) {
      double sum = 0.0;
      for (int c = 0; c < channels; ++c) sum += chunk[static_cast<size_t>(i * channels + c)];
      mono.push_back(static_cast<float>(sum / channels));
    }
  }
  if (sf_error(file) != SF_ERR_NO_ERROR) fail_file(path, std::string("cannot decode audio: ") + sf_strerror(file));
  return mono;
}

}  // namespace

Audio decode_file(const std::string& path) {
  // libsndfile's own messages for these are misleading ("System error", "possibly a pipe?").
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_file(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail_file(path, "not a regular file");
  if (std::filesystem::file_size(path, ec) == 0) fail_file(path, "empty file");
  SF_INFO info{};
  SndfileHandle file(sf_open(path.c_str(), SFM_READ, &info));
  if (!file) fail_file(path, "not a decodable audio file (unknown format or corrupt data)");
  if (info.channels <= 0 || info.samplerate <= 0) fail_file(path, "audio header has no channels or sample rate");

  Audio audio;
  audio.sample_rate = info.samplerate;
  audio.samples = read_mono(file.get(), info.channels, path);
  if (audio.samples.empty()) fail_file(path, "contains no audio samples");
  for (float v : audio.samples) {
    if (!std::isfinite(v)) fail_file(path, "contains NaN or infinite samples");
  }
  return audio;
}

}  // namespace troupe::audio
