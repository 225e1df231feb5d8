// Music decoding through our wrapper (audio/decode.h): libsndfile and the codecs under it on
// arbitrary files. The first byte picks the extension, since a user's file may be named anything.
#include <cstdint>
#include <string>

#include "audio/decode.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* const kExtensions[] = {".wav", ".mp3", ".flac", ".ogg"};
  const char* extension = size > 0 ? kExtensions[data[0] % 4] : ".wav";
  const std::string path = troupe::fuzz::input_file(data, size, extension);
  troupe::fuzz::expect_only_troupe_errors([&] { troupe::audio::decode_file(path); });
  return 0;
}
