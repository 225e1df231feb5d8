#include "core/npz.h"

#include <zip.h>

#include <algorithm>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"

namespace troupe {
namespace {

constexpr char kNpySuffix[] = ".npy";
constexpr size_t kReadChunk = size_t{1} << 20;

struct ZipDiscard {
  void operator()(zip_t* zip) const { zip_discard(zip); }
};
struct ZipFileClose {
  void operator()(zip_file_t* file) const { zip_fclose(file); }
};
// Owners, so that a throw never leaks a libzip handle.
using ZipArchive = std::unique_ptr<zip_t, ZipDiscard>;
using ZipMember = std::unique_ptr<zip_file_t, ZipFileClose>;

std::string zip_error_text(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string text = zip_error_strerror(&error);
  zip_error_fini(&error);
  return text;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Whether Unicode allows `cp` in text (surrogates and values past U+10FFFF it does not).
bool is_scalar_value(uint32_t cp) { return cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF); }

// `cp` must satisfy is_scalar_value.
void append_utf8(uint32_t cp, std::string& out) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// Decodes strict UTF-8 (no overlong forms, surrogates or values past U+10FFFF).
std::vector<uint32_t> utf8_code_points(const std::string& utf8, const std::string& what) {
  std::vector<uint32_t> cps;
  for (size_t i = 0; i < utf8.size();) {
    const auto lead = static_cast<unsigned char>(utf8[i]);
    const size_t length = lead < 0x80           ? 1
                          : (lead >> 5) == 0x06 ? 2
                          : (lead >> 4) == 0x0E ? 3
                          : (lead >> 3) == 0x1E ? 4
                                                : 0;  // a continuation byte or 0xF8-0xFF cannot lead
    if (length == 0 || i + length > utf8.size()) fail_file(what, "string is not valid UTF-8");
    uint32_t cp = length == 1 ? lead : lead & (0x7F >> length);
    for (size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(utf8[i + k]);
      if ((next & 0xC0) != 0x80) fail_file(what, "string is not valid UTF-8");
      cp = (cp << 6) | (next & 0x3F);
    }
    static constexpr uint32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};  // below these, overlong
    if (cp < kSmallest[length] || !is_scalar_value(cp)) fail_file(what, "string is not valid UTF-8");
    cps.push_back(cp);
    i += length;
  }
  return cps;
}

// A 0-d '<U<n>' member: n UTF-32LE code units, NUL-padded.
std::string decode_unicode_scalar(const NpyHeader& header, const std::string& bytes, const std::string& where) {
  if (!header.shape.empty()) fail_file(where, "string arrays are not supported, only single strings");
  size_t units = 0;
  try {
    units = std::stoul(header.descr.substr(2));
  } catch (const std::exception&) {
    fail_file(where, "malformed unicode dtype '" + header.descr + "'");
  }
  if ((bytes.size() - header.data_offset) / 4 < units) fail_file(where, "truncated npy data");
  std::vector<uint32_t> cps(units);
  for (size_t i = 0; i < units; ++i) {
    const auto* unit = reinterpret_cast<const unsigned char*>(bytes.data() + header.data_offset + 4 * i);
    cps[i] = unit[0] | (unit[1] << 8) | (unit[2] << 16) | (uint32_t(unit[3]) << 24);
  }
  while (!cps.empty() && cps.back() == 0) cps.pop_back();  // NumPy's padding; inner NULs are text
  std::string utf8;
  for (const uint32_t cp : cps) {
    if (!is_scalar_value(cp)) fail_file(where, "string holds an invalid code point");
    append_utf8(cp, utf8);
  }
  return utf8;
}

void read_member_into(zip_t* zip, zip_uint64_t index, const std::string& path, Npz& npz) {
  const char* raw_name = zip_get_name(zip, index, 0);
  if (raw_name == nullptr) fail_file(path, std::string("unreadable member name: ") + zip_strerror(zip));
  std::string name = raw_name;
  const std::string where = path + " member " + name;
  ZipMember file(zip_fopen_index(zip, index, 0));
  if (!file) fail_file(where, std::string("cannot open: ") + zip_strerror(zip));
  // Read by chunks rather than trusting the directory's size, which a corrupt archive can inflate.
  std::string bytes;
  for (;;) {
    const size_t old = bytes.size();
    bytes.resize(old + kReadChunk);
    const zip_int64_t got = zip_fread(file.get(), &bytes[old], kReadChunk);
    if (got < 0) fail_file(where, std::string("cannot read: ") + zip_file_strerror(file.get()));
    bytes.resize(old + static_cast<size_t>(got));
    if (got == 0) break;
  }
  if (ends_with(name, kNpySuffix)) name.resize(name.size() - (sizeof(kNpySuffix) - 1));
  const NpyHeader header = parse_npy_header(bytes, where);
  if (header.descr.rfind("<U", 0) == 0)
    npz.strings[name] = decode_unicode_scalar(header, bytes, where);
  else
    npz.arrays[name] = parse_npy(bytes, where);
}

}  // namespace

const NpyArray& Npz::array(const std::string& name) const {
  const auto it = arrays.find(name);
  if (it == arrays.end()) fail_file(path, "has no array '" + name + "'");
  return it->second;
}

const std::string& Npz::string(const std::string& name) const {
  const auto it = strings.find(name);
  if (it == strings.end()) fail_file(path, "has no string '" + name + "'");
  return it->second;
}

Npz read_npz(const std::string& path) {
  int code = 0;
  ZipArchive zip(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
  if (!zip) fail_file(path, "cannot open as .npz: " + zip_error_text(code));
  Npz npz;
  npz.path = path;
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) read_member_into(zip.get(), static_cast<zip_uint64_t>(i), path, npz);
  return npz;
}

void NpzWriter::add_npy(const std::string& name, std::string npy) {
  const std::string member = name + kNpySuffix;
  for (const auto& existing : members_)
    if (existing.first == member) throw Error("npz member '" + name + "' added twice");
  members_.emplace_back(member, std::move(npy));
}

void NpzWriter::add(const std::string& name, const NpyArray& array) { add_npy(name, npy_bytes(array)); }

void NpzWriter::add_float32(const std::string& name, const std::vector<size_t>& shape, const float* data) {
  add_npy(name, npy_bytes_float32(shape, data));
}

void NpzWriter::add_int64(const std::string& name, int64_t value) {
  add_npy(name, npy_bytes("<i8", {}, std::string(reinterpret_cast<const char*>(&value), sizeof value)));
}

void NpzWriter::add_string(const std::string& name, const std::string& utf8) {
  const std::vector<uint32_t> cps = utf8_code_points(utf8, "npz member '" + name + "'");
  // NumPy gives the empty string the dtype '<U1', one NUL unit.
  std::string data(4 * std::max<size_t>(cps.size(), 1), '\0');
  for (size_t i = 0; i < cps.size(); ++i)
    for (int b = 0; b < 4; ++b) data[4 * i + b] = static_cast<char>((cps[i] >> (8 * b)) & 0xFF);
  add_npy(name, npy_bytes("<U" + std::to_string(data.size() / 4), {}, data));
}

namespace {
constexpr zip_uint16_t kDosDate1980 = (0 << 9) | (1 << 5) | 1;  // years since 1980, month, day
}  // namespace

void NpzWriter::write(const std::string& path) const {
  // libzip deletes an archive with no entries instead of writing one.
  if (members_.empty()) fail_file(path, "an .npz needs at least one member");
  write_path_atomically(path, [&](const std::string& tmp) {
    int code = 0;
    ZipArchive zip(zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code));
    if (!zip) fail_file(path, "cannot create: " + zip_error_text(code));
    for (const auto& [member, bytes] : members_) {
      zip_source_t* source = zip_source_buffer(zip.get(), bytes.data(), bytes.size(), 0);
      const zip_int64_t index = source ? zip_file_add(zip.get(), member.c_str(), source, ZIP_FL_ENC_UTF_8) : -1;
      if (index < 0) {
        zip_source_free(source);
        fail_file(path, "cannot add " + member + ": " + zip_strerror(zip.get()));
      }
      if (zip_set_file_compression(zip.get(), static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0) != 0)
        fail_file(path, "cannot store " + member + " uncompressed: " + zip_strerror(zip.get()));
      // numpy's savez stamps every member 1980-01-01 00:00 (DOS time 0, date 0x21) instead of
      // the clock, so the same arrays give the same bytes: a dance of one seed hashes the same.
      if (zip_file_set_dostime(zip.get(), static_cast<zip_uint64_t>(index), 0, kDosDate1980, 0) != 0)
        fail_file(path, "cannot stamp " + member + ": " + zip_strerror(zip.get()));
    }
    if (zip_close(zip.get()) != 0) fail_file(path, std::string("cannot write: ") + zip_strerror(zip.get()));
    zip.release();  // zip_close freed it
  });
}

}  // namespace troupe
