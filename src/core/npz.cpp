#include "core/npz.h"

#include <zip.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input.h"

namespace troupe {
namespace {

constexpr char kNpySuffix[] = ".npy";
constexpr size_t kReadChunk = size_t{1} << 20;
// A member's first read: room for any header parse_npy_header accepts (10,000 bytes, as NumPy).
constexpr size_t kMaxHeaderBytes = size_t{1} << 16;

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

// The code units of a 0-d '<U<n>' member (n UTF-32 units); string arrays are refused.
size_t unicode_units(const NpyHeader& header, const std::string& where) {
  if (!header.shape.empty()) fail_file(where, "string arrays are not supported, only single strings");
  const std::string digits = header.descr.substr(2);
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
    fail_file(where, "malformed unicode dtype " + quote(header.descr));
  return std::stoul(digits);
}

// A 0-d '<U<n>' member: n UTF-32LE code units, NUL-padded; `bytes` holds all of them.
std::string decode_unicode_scalar(const NpyHeader& header, const std::string& bytes, const std::string& where) {
  const size_t units = unicode_units(header, where);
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

// Appends up to `count` more bytes of the member to `bytes`; returns false at its end.
bool read_more(zip_file_t* file, size_t count, std::string& bytes, const std::string& where) {
  while (count > 0) {
    const size_t old = bytes.size();
    const size_t chunk = std::min(count, kReadChunk);
    bytes.resize(old + chunk);
    const zip_int64_t got = zip_fread(file, &bytes[old], chunk);
    if (got < 0) fail_file(where, std::string("cannot read: ") + zip_file_strerror(file));
    bytes.resize(old + static_cast<size_t>(got));
    if (got == 0) return false;
    count -= static_cast<size_t>(got);
  }
  return true;
}

// Reads one member, its header first: the data it declares must fit what is left of `budget`
// and the size the zip directory declares, so a member that would inflate to gigabytes is
// refused before it is inflated, and no more than one byte past the data the header needs is
// ever inflated.
void read_member_into(zip_t* zip, zip_uint64_t index, const std::string& path, size_t& budget, Npz& npz) {
  const char* raw_name = zip_get_name(zip, index, 0);
  if (raw_name == nullptr) fail_file(path, std::string("unreadable member name: ") + zip_strerror(zip));
  std::string name = raw_name;
  const std::string where = path + " member " + quote(name);
  ZipMember file(zip_fopen_index(zip, index, 0));
  if (!file) fail_file(where, std::string("cannot open: ") + zip_strerror(zip));
  std::string bytes;
  read_more(file.get(), kMaxHeaderBytes, bytes, where);
  const NpyHeader header = parse_npy_header(bytes, where);
  const bool is_string = header.descr.rfind("<U", 0) == 0;
  const size_t data_bytes = is_string ? 4 * unicode_units(header, where) : npy_data_size(header.descr, header.shape, where);
  if (data_bytes > budget)
    fail_file(where, "its npy header declares " + std::to_string(data_bytes) + " bytes of data, more than the " +
                         std::to_string(budget) + " this archive may still hold");
  const size_t needed = header.data_offset + data_bytes;
  zip_stat_t stat;
  if (zip_stat_index(zip, index, 0, &stat) == 0 && (stat.valid & ZIP_STAT_SIZE) && stat.size < needed)
    fail_file(where, "truncated npy data: the zip declares " + std::to_string(stat.size) + " bytes, its header needs " +
                         std::to_string(needed));
  if (bytes.size() < needed) read_more(file.get(), needed - bytes.size(), bytes, where);
  if (bytes.size() < needed)
    fail_file(where, "truncated npy data: expected " + std::to_string(needed) + " bytes, found " +
                         std::to_string(bytes.size()));
  // The member must end here: reading to its end is also what makes libzip check its CRC.
  if (bytes.size() > needed || read_more(file.get(), 1, bytes, where))
    fail_file(where, "holds more bytes than its npy header declares (" + std::to_string(needed) + ")");
  budget -= data_bytes;
  if (ends_with(name, kNpySuffix)) name.resize(name.size() - (sizeof(kNpySuffix) - 1));
  if (is_string)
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

Npz read_npz(const std::string& path, size_t max_bytes) {
  int code = 0;
  ZipArchive zip(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
  if (!zip) fail_file(path, "cannot open as .npz: " + zip_error_text(code));
  Npz npz;
  npz.path = path;
  size_t budget = max_bytes;
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  try {
    for (zip_int64_t i = 0; i < count; ++i)
      read_member_into(zip.get(), static_cast<zip_uint64_t>(i), path, budget, npz);
  } catch (const std::bad_alloc&) {
    fail_file(path, "out of memory reading its arrays (" + std::to_string(max_bytes - budget) + " bytes read)");
  }
  return npz;
}

void check_zip_integrity(const std::string& path, size_t max_bytes) {
  int code = 0;
  ZipArchive zip(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
  if (!zip) fail_file(path, "not a readable archive: " + zip_error_text(code));
  std::vector<char> chunk(kReadChunk);
  size_t total = 0;
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    ZipMember member(zip_fopen_index(zip.get(), static_cast<zip_uint64_t>(i), 0));
    const char* name = zip_get_name(zip.get(), static_cast<zip_uint64_t>(i), 0);
    const std::string what = "archive member " + quote(name ? name : "?");
    if (!member) fail_file(path, what + " does not open: " + zip_strerror(zip.get()));
    for (;;) {
      const zip_int64_t got = zip_fread(member.get(), chunk.data(), chunk.size());
      if (got < 0) fail_file(path, what + " is corrupt: " + zip_file_strerror(member.get()));
      if (got == 0) break;
      total += static_cast<size_t>(got);
      if (total > max_bytes) fail_file(path, "archive holds more than " + std::to_string(max_bytes) + " bytes");
    }
  }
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
