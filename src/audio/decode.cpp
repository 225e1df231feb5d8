#include "audio/decode.h"

#include <sndfile.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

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

// libmpg123 (libsndfile's MP3 decoder) writes "Note: Illegal Audio-MPEG-Header ..." and its
// "[src/libmpg123/...] error: ..." lines straight to stderr, and the handle libsndfile makes for
// it cannot be told to be quiet. While any decode runs, stderr goes to a scratch file; when the
// last one ends, stderr comes back and whatever else was written meanwhile (another thread's
// log line) is passed on, without the decoder's lines. Our own message about the file is the
// one line the user sees.
class DecoderChatterFilter {
 public:
  DecoderChatterFilter() {
    std::lock_guard<std::mutex> lock(mutex());
    State& s = state();
    if (s.active++ > 0) return;
    std::fflush(stderr);
    s.scratch = std::tmpfile();
    s.saved_fd = s.scratch ? dup(STDERR_FILENO) : -1;
    if (s.saved_fd < 0 || dup2(fileno(s.scratch), STDERR_FILENO) < 0) restore(s);  // unfiltered, not lost
  }
  ~DecoderChatterFilter() {
    std::lock_guard<std::mutex> lock(mutex());
    State& s = state();
    if (--s.active == 0) restore(s);
  }
  DecoderChatterFilter(const DecoderChatterFilter&) = delete;
  DecoderChatterFilter& operator=(const DecoderChatterFilter&) = delete;

 private:
  struct State {
    int active = 0;
    int saved_fd = -1;
    std::FILE* scratch = nullptr;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static State& state() {
    static State s;
    return s;
  }
  static bool from_decoder(const std::string& line) {
    return line.rfind("Note: ", 0) == 0 || line.find("libmpg123") != std::string::npos;
  }
  // Puts stderr back and passes on what was not the decoder's.
  static void restore(State& s) {
    std::fflush(stderr);
    if (s.saved_fd >= 0) {
      dup2(s.saved_fd, STDERR_FILENO);
      close(s.saved_fd);
      s.saved_fd = -1;
    }
    if (!s.scratch) return;
    std::rewind(s.scratch);
    char buffer[4096];
    std::string line;
    while (std::fgets(buffer, sizeof buffer, s.scratch)) {
      line += buffer;
      if (line.back() != '\n' && !std::feof(s.scratch)) continue;  // a line longer than the buffer
      if (!from_decoder(line)) std::fputs(line.c_str(), stderr);
      line.clear();
    }
    if (!line.empty() && !from_decoder(line)) std::fputs(line.c_str(), stderr);
    std::fclose(s.scratch);
    s.scratch = nullptr;
  }
};

}  // namespace

Audio decode_file(const std::string& path) {
  // libsndfile's own messages for these are misleading ("System error", "possibly a pipe?").
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_file(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) fail_file(path, "not a regular file");
  if (std::filesystem::file_size(path, ec) == 0) fail_file(path, "empty file");
  const DecoderChatterFilter quiet;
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
