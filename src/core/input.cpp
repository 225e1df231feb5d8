#include "core/input.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace troupe {
namespace {

bool is_utf8_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// Bytes of the well-formed UTF-8 character at text[i] (structurally: a lead byte and its
// continuation bytes), or 0 when there is none there.
size_t utf8_length_at(std::string_view text, size_t i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  const size_t length = lead < 0x80 ? 1 : (lead >> 5) == 0x06 ? 2 : (lead >> 4) == 0x0E ? 3 : (lead >> 3) == 0x1E ? 4 : 0;
  if (length == 0 || i + length > text.size()) return 0;
  for (size_t k = 1; k < length; ++k)
    if (!is_utf8_continuation(text[i + k])) return 0;
  return length;
}

void append_hex_escape(unsigned char c, std::string& out) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "\\x%02x", c);
  out += hex;
}

// `text` cut to at most `max_chars` bytes without splitting a UTF-8 sequence, escaped to one line.
std::string escaped_prefix(std::string_view text, size_t max_chars, bool* cut) {
  size_t end = std::min(text.size(), max_chars);
  if (end < text.size())
    while (end > 0 && is_utf8_continuation(text[end])) --end;
  *cut = end < text.size();
  // Escaped: quotes and backslashes, control characters, and bytes that are not UTF-8 (a
  // terminal would garble them).
  std::string out;
  for (size_t i = 0; i < end;) {
    const auto c = static_cast<unsigned char>(text[i]);
    const size_t length = utf8_length_at(text, i);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F || length == 0) {
      append_hex_escape(c, out);
    } else {
      out.append(text.substr(i, length));
      i += length;
      continue;
    }
    ++i;
  }
  return out;
}

}  // namespace

std::string quote(std::string_view text, size_t max_chars) {
  bool cut = false;
  const std::string shown = escaped_prefix(text, max_chars, &cut);
  if (!cut) return "\"" + shown + "\"";
  return "\"" + shown + "...\" (" + std::to_string(text.size()) + " bytes)";
}

std::string clip(std::string_view text, size_t max_chars) {
  bool cut = false;
  const std::string shown = escaped_prefix(text, max_chars, &cut);
  return cut ? shown + "..." : shown;
}

std::string read_text_file(const std::string& path, size_t max_bytes, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail_file(path, "no such file (expected " + what + ")");
  if (fs::is_directory(status)) fail_file(path, "is a directory, expected " + what);
  if (!fs::is_regular_file(status)) fail_file(path, "not a regular file (expected " + what + ")");
  const auto too_large = [&] {
    fail_file(path, "is larger than " + std::to_string(max_bytes) + " bytes, too large for " + what);
  };
  const uintmax_t measured = fs::file_size(path, ec);
  if (measured > max_bytes) too_large();
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_file(path, "cannot open (unreadable)");
  // One byte past the measured size, to notice a file that grew since (past the limit, maybe).
  std::string text(static_cast<size_t>(measured) + 1, '\0');
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  if (in.bad()) fail_file(path, "cannot read");
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > measured) fail_file(path, "grew while it was read");
  return text;
}

void check_fps(const std::string& where, double fps) {
  if (fps >= kMinFps && fps <= kMaxFps) return;  // false for NaN
  char text[64];
  std::snprintf(text, sizeof text, "%g", fps);
  fail_file(where, "fps is " + std::string(text) + ", expected " + std::to_string(static_cast<int>(kMinFps)) + " to " +
                       std::to_string(static_cast<int>(kMaxFps)));
}

}  // namespace troupe
