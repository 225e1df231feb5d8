#pragma once
// Writing mono 16-bit PCM WAV files, the format the slicing pipelines store (slice.h), so that a
// written file decodes to what the features were meant to see.
#include <string>
#include <vector>

namespace troupe::audio {

// Writes `samples` (clipped to [-1, 1], rounded to the nearest of 65536 levels) as a mono PCM16
// WAV at `sample_rate`. The file is encoded in memory and moved into place atomically, so a failed
// write leaves nothing under `path`. Throws troupe::Error naming `path`.
void write_wav_pcm16(const std::string& path, const std::vector<float>& samples, int sample_rate);

}  // namespace troupe::audio
