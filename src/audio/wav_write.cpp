#include "audio/wav_write.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"

namespace troupe::audio {

namespace {

constexpr double kPcm16Scale = 32768.0;

// A growable in-memory file behind libsndfile's virtual I/O, so that encoding needs no temporary
// file of its own and the bytes reach the disk through write_file_atomically.
struct MemoryFile {
  std::vector<char> bytes;
  sf_count_t position = 0;
};

MemoryFile& memory(void* user) { return *static_cast<MemoryFile*>(user); }

sf_count_t memory_length(void* user) { return static_cast<sf_count_t>(memory(user).bytes.size()); }

sf_count_t memory_seek(sf_count_t offset, int whence, void* user) {
  MemoryFile& file = memory(user);
  const sf_count_t base = whence == SEEK_CUR ? file.position : whence == SEEK_END ? memory_length(user) : 0;
  if (base + offset < 0) return -1;
  file.position = base + offset;
  return file.position;
}

sf_count_t memory_read(void* destination, sf_count_t count, void* user) {
  MemoryFile& file = memory(user);
  const sf_count_t available = std::max<sf_count_t>(0, memory_length(user) - file.position);
  const sf_count_t n = std::min(count, available);
  if (n > 0) std::memcpy(destination, file.bytes.data() + file.position, static_cast<size_t>(n));
  file.position += n;
  return n;
}

sf_count_t memory_write(const void* source, sf_count_t count, void* user) {
  MemoryFile& file = memory(user);
  const auto end = static_cast<size_t>(file.position + count);
  if (end > file.bytes.size()) file.bytes.resize(end);
  std::memcpy(file.bytes.data() + file.position, source, static_cast<size_t>(count));
  file.position += count;
  return count;
}

sf_count_t memory_tell(void* user) { return memory(user).position; }

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};

// Rounded to the nearest level rather than left to libsndfile, whose float conversion depends on
// its version and clipping mode.
std::vector<short> to_pcm16(const std::vector<float>& samples) {
  std::vector<short> levels(samples.size());
  std::transform(samples.begin(), samples.end(), levels.begin(), [](float x) {
    const double clipped = std::clamp(static_cast<double>(x), -1.0, 1.0);
    const double level = std::clamp(std::nearbyint(clipped * kPcm16Scale), -kPcm16Scale, kPcm16Scale - 1.0);
    return static_cast<short>(level);
  });
  return levels;
}

MemoryFile encode(const std::string& path, const std::vector<float>& samples, int sample_rate) {
  for (float x : samples) {
    if (!std::isfinite(x)) fail_file(path, "cannot write NaN or infinite samples");
  }
  MemoryFile file;
  SF_VIRTUAL_IO io{memory_length, memory_seek, memory_read, memory_write, memory_tell};
  SF_INFO info{};
  info.samplerate = sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  std::unique_ptr<SNDFILE, SndfileCloser> sound(sf_open_virtual(&io, SFM_WRITE, &info, &file));
  if (!sound) fail_file(path, std::string("cannot encode WAV: ") + sf_strerror(nullptr));
  const std::vector<short> levels = to_pcm16(samples);
  const auto count = static_cast<sf_count_t>(levels.size());
  if (sf_write_short(sound.get(), levels.data(), count) != count) {
    fail_file(path, std::string("cannot encode WAV: ") + sf_strerror(sound.get()));
  }
  sound.reset();  // closing writes the final header sizes
  return file;
}

}  // namespace

void write_wav_pcm16(const std::string& path, const std::vector<float>& samples, int sample_rate) {
  if (sample_rate <= 0) fail_file(path, "sample rate must be positive, got " + std::to_string(sample_rate));
  const MemoryFile file = encode(path, samples, sample_rate);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(file.bytes.data(), static_cast<std::streamsize>(file.bytes.size()));
  });
}

}  // namespace troupe::audio
