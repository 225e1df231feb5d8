#pragma once
// Untrusted input, the same way everywhere: how much of it a message may echo, how small text
// inputs (plans, model cards, split lists) are read whole, and the frame rates Troupe accepts.
// A hostile file must end as one short "<input>: <problem>" line, never as a library's exception,
// a megabyte of echoed text or a file that other programs cannot read.
#include <cstddef>
#include <string>
#include <string_view>

namespace troupe {

// Characters of an input a message quotes; more is cut and said to be cut.
constexpr size_t kQuoteChars = 40;

// `text` in double quotes for a message: at most `max_chars` bytes of it (cut on a UTF-8 boundary,
// then "..." and its full length), control characters and quotes escaped so that it stays one line.
std::string quote(std::string_view text, size_t max_chars = kQuoteChars);

// A library's message (which may repeat the input, e.g. a JSON parser's "last read: ...") cut
// and escaped the same way, without quotes.
std::string clip(std::string_view text, size_t max_chars = 4 * kQuoteChars);

// The whole of a regular file of at most `max_bytes`; throws Error naming `path` for a missing
// file, a directory, a larger file or a read error. `what` says what the file was meant to be.
std::string read_text_file(const std::string& path, size_t max_bytes, const std::string& what);

// Motion frame rates Troupe reads and writes: outside this, times in GLB and BVH overflow or
// vanish (1/fps), and no dance tool plays the file.
constexpr double kMinFps = 1;
constexpr double kMaxFps = 1000;
// Throws Error "<where>: fps is <fps>, expected 1 to 1000" for anything else, NaN included.
void check_fps(const std::string& where, double fps);

}  // namespace troupe
