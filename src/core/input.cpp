#include "core/input.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace troupe {
namespace {

bool is_utf8_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// `text` cut to at most `max_chars` bytes without splitting a UTF-8 sequence, escaped to one line.
std::string escaped_prefix(std::string_view text, size_t max_chars, bool* cut) {
  size_t end = std::min(text.size(), max_chars);
  if (end < text.size())
    while (end > 0 && is_utf8_continuation(text[end])) --end;
  *cut = end < text.size();
  std::string out;
  for (size_t i = 0; i < end; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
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
