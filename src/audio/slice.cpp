#include "audio/slice.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace troupe::audio {

float pcm16_round_trip(float x) {
  const double level = std::clamp(std::floor(static_cast<double>(x) * 32768.0), -32768.0, 32767.0);
  return static_cast<float>(level / 32768.0);
}

namespace {
Audio quantised_copy(const Audio& audio, size_t begin, size_t count) {
  Audio slice;
  slice.sample_rate = audio.sample_rate;
  slice.samples.resize(count);
  std::transform(audio.samples.begin() + begin, audio.samples.begin() + begin + count, slice.samples.begin(),
                 pcm16_round_trip);
  return slice;
}
}  // namespace

std::vector<Audio> slice_windows(const Audio& audio, double stride_seconds) {
  // Python's int() truncates, as the reference scripts do.
  const auto window = static_cast<size_t>(kSliceSeconds * audio.sample_rate);
  const auto stride = static_cast<size_t>(stride_seconds * audio.sample_rate);
  if (stride == 0) throw Error("slice stride must be at least one sample");
  std::vector<Audio> slices;
  for (size_t start = 0; start + window <= audio.samples.size(); start += stride) {
    slices.push_back(quantised_copy(audio, start, window));
  }
  return slices;
}

Audio whole_file_slice(const Audio& audio) { return quantised_copy(audio, 0, audio.samples.size()); }

}  // namespace troupe::audio
