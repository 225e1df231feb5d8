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

namespace {
struct SliceGrid {
  size_t window, stride;
};
SliceGrid slice_grid(const Audio& audio, double window_seconds, double stride_seconds) {
  // Python's int() truncates, as the reference scripts do.
  const SliceGrid grid{static_cast<size_t>(window_seconds * audio.sample_rate),
                       static_cast<size_t>(stride_seconds * audio.sample_rate)};
  if (grid.window == 0 || grid.stride == 0) throw Error("slice window and stride must be at least one sample");
  return grid;
}
}  // namespace

size_t slice_count(const Audio& audio, double window_seconds, double stride_seconds) {
  const SliceGrid grid = slice_grid(audio, window_seconds, stride_seconds);
  if (audio.samples.size() < grid.window) return 0;
  return (audio.samples.size() - grid.window) / grid.stride + 1;
}

Audio slice_window(const Audio& audio, size_t index, double window_seconds, double stride_seconds) {
  if (index >= slice_count(audio, window_seconds, stride_seconds)) throw Error("slice index past the last window");
  const SliceGrid grid = slice_grid(audio, window_seconds, stride_seconds);
  return quantised_copy(audio, index * grid.stride, grid.window);
}

Audio slice_samples(const Audio& audio, size_t first, size_t count) {
  if (first + count > audio.samples.size()) throw Error("audio slice past the end of the song");
  return quantised_copy(audio, first, count);
}

std::vector<Audio> slice_windows(const Audio& audio, double window_seconds, double stride_seconds) {
  std::vector<Audio> slices;
  const size_t count = slice_count(audio, window_seconds, stride_seconds);
  for (size_t i = 0; i < count; ++i) slices.push_back(slice_window(audio, i, window_seconds, stride_seconds));
  return slices;
}

Audio whole_file_slice(const Audio& audio) { return quantised_copy(audio, 0, audio.samples.size()); }

}  // namespace troupe::audio
