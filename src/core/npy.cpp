#include "core/npy.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input.h"

namespace troupe {

size_t NpyArray::size() const {
  return std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<size_t>());
}

namespace {

constexpr char kMagic[] = "\x93NUMPY";
// NumPy's own reader refuses longer headers (np.load's max_header_size).
constexpr size_t kMaxHeaderLength = 10000;
constexpr size_t kNotFound = std::numeric_limits<size_t>::max();
constexpr char kSpace[] = " \t\r\n";

// Where the value of `'key':` starts in the header's dict text, or kNotFound. Scanned by hand:
// std::regex matches recursively, one stack frame a character, and a header of a few thousand
// bytes overflowed the stack under AddressSanitizer (65,000 bytes did without it).
size_t value_of(const std::string& text, const std::string& key) {
  size_t at = text.find("'" + key + "'");
  if (at == std::string::npos) return kNotFound;
  at = text.find_first_not_of(kSpace, at + key.size() + 2);
  if (at == std::string::npos || text[at] != ':') return kNotFound;
  at = text.find_first_not_of(kSpace, at + 1);
  return at == std::string::npos ? kNotFound : at;
}

// The text from `at`, which must be `open`, up to the next `close` (both left out), if both are there.
std::optional<std::string> enclosed(const std::string& text, size_t at, char open, char close) {
  if (at == kNotFound || text[at] != open) return std::nullopt;
  const size_t end = text.find(close, at + 1);
  if (end == std::string::npos) return std::nullopt;
  return text.substr(at + 1, end - at - 1);
}

NpyHeader parse_header_text(const std::string& text, const std::string& name) {
  NpyHeader h;
  const auto descr = enclosed(text, value_of(text, "descr"), '\'', '\'');
  if (!descr) fail_file(name, "npy header has no 'descr'");
  h.descr = *descr;
  const size_t order = value_of(text, "fortran_order");
  const bool is_true = order != kNotFound && text.compare(order, 4, "True") == 0;
  if (!is_true && (order == kNotFound || text.compare(order, 5, "False") != 0))
    fail_file(name, "npy header has no 'fortran_order'");
  h.fortran_order = is_true;
  const auto shape = enclosed(text, value_of(text, "shape"), '(', ')');
  if (!shape) fail_file(name, "npy header has no 'shape'");
  std::stringstream dims(*shape);
  std::string item;
  while (std::getline(dims, item, ',')) {
    if (item.find_first_not_of(" ") == std::string::npos) continue;
    try {
      h.shape.push_back(static_cast<size_t>(std::stoull(item)));
    } catch (const std::exception&) {
      fail_file(name, "npy shape is not a tuple of integers");
    }
  }
  return h;
}

template <typename T>
void decode_as(const char* src, size_t n, std::vector<double>& out) {
  out.resize(n);
  for (size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, src + i * sizeof(T), sizeof(T));
    out[i] = static_cast<double>(v);
  }
}

// Whether `v` converts to T without changing its value (casting one that does not is undefined).
template <typename T>
bool fits(double v) {
  if constexpr (std::is_floating_point_v<T>) {
    return !std::isfinite(v) || std::fabs(v) <= static_cast<double>(std::numeric_limits<T>::max());
  } else {
    return v == std::floor(v) && v >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
           v < static_cast<double>(std::numeric_limits<T>::max()) + 1.0;
  }
}

// Appends `values` as T elements; returns the index of the first value T cannot hold, or kNotFound.
template <typename T>
size_t encode_as(const std::vector<double>& values, std::string& out) {
  out.resize(values.size() * sizeof(T));
  for (size_t i = 0; i < values.size(); ++i) {
    if (!fits<T>(values[i])) return i;
    const T v = static_cast<T>(values[i]);
    std::memcpy(&out[i * sizeof(T)], &v, sizeof(T));
  }
  return kNotFound;
}

struct Codec {
  const char* descr;
  size_t size;
  void (*decode)(const char* src, size_t n, std::vector<double>& out);
  size_t (*encode)(const std::vector<double>& values, std::string& out);
};

template <typename Stored, typename Written = Stored>
constexpr Codec codec(const char* descr) {
  return {descr, sizeof(Stored), &decode_as<Stored>, &encode_as<Written>};
}

constexpr Codec kCodecs[] = {
    codec<float>("<f4"),    codec<double>("<f8"),   codec<int8_t>("|i1"),   codec<int16_t>("<i2"),
    codec<int32_t>("<i4"),  codec<int64_t>("<i8"),  codec<uint8_t>("|u1"),  codec<uint16_t>("<u2"),
    codec<uint32_t>("<u4"), codec<uint64_t>("<u8"),
    codec<uint8_t, bool>("|b1"),  // bool bytes read as stored; only 0 and 1 may be written
};

const Codec& find_codec(const std::string& descr, const std::string& name) {
  for (const Codec& c : kCodecs)
    if (descr == c.descr) return c;
  fail_file(name, "unsupported npy dtype " + quote(descr) + " (need little-endian float, int or bool)");
}

// Reorders Fortran (column-major) data into C order.
std::vector<double> fortran_to_c(const std::vector<double>& f, const std::vector<size_t>& shape) {
  std::vector<double> c(f.size());
  const size_t nd = shape.size();
  std::vector<size_t> index(nd, 0);
  for (size_t flat_c = 0; flat_c < c.size(); ++flat_c) {
    size_t flat_f = 0, stride = 1;
    for (size_t d = 0; d < nd; ++d) {
      flat_f += index[d] * stride;
      stride *= shape[d];
    }
    c[flat_c] = f[flat_f];
    for (size_t d = nd; d-- > 0;) {  // advance the C-order multi-index
      if (++index[d] < shape[d]) break;
      index[d] = 0;
    }
  }
  return c;
}

// `src` must hold npy_data_size(descr, shape) bytes.
NpyArray decode(const std::string& descr, const std::vector<size_t>& shape, bool fortran_order, const char* src,
                const std::string& name) {
  NpyArray arr;
  arr.shape = shape;
  arr.dtype = descr;
  find_codec(descr, name).decode(src, arr.size(), arr.data);
  if (fortran_order && arr.shape.size() > 1) arr.data = fortran_to_c(arr.data, arr.shape);
  return arr;
}

}  // namespace

NpyHeader parse_npy_header(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) fail_file(name, "not an npy file (bad magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail_file(name, "truncated npy header");
    for (int i = 0; i < 4; ++i) header_len |= size_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  } else {
    fail_file(name, "unsupported npy format version " + std::to_string(major));
  }
  if (header_len > kMaxHeaderLength)
    fail_file(name, "npy header is " + std::to_string(header_len) + " bytes, more than the " +
                        std::to_string(kMaxHeaderLength) + " NumPy reads");
  if (bytes.size() < offset + header_len) fail_file(name, "truncated npy header");
  NpyHeader h = parse_header_text(bytes.substr(offset, header_len), name);
  h.data_offset = offset + header_len;
  return h;
}

size_t npy_element_size(const std::string& descr, const std::string& name) { return find_codec(descr, name).size; }

size_t npy_data_size(const std::string& descr, const std::vector<size_t>& shape, const std::string& name) {
  size_t bytes = find_codec(descr, name).size;
  for (size_t d : shape) {
    if (d != 0 && bytes > std::numeric_limits<size_t>::max() / d) fail_file(name, "npy shape is too large");
    bytes *= d;
  }
  return bytes;
}

NpyArray parse_npy(const std::string& bytes, const std::string& name) {
  const NpyHeader h = parse_npy_header(bytes, name);
  const size_t needed = npy_data_size(h.descr, h.shape, name);
  const size_t available = bytes.size() - h.data_offset;
  if (available < needed)
    fail_file(name, "truncated npy data: expected " + std::to_string(needed) + " bytes, found " +
                        std::to_string(available));
  return decode(h.descr, h.shape, h.fortran_order, bytes.data() + h.data_offset, name);
}

NpyArray decode_npy_data(const std::string& descr, const std::vector<size_t>& shape, bool fortran_order,
                         const std::string& raw, const std::string& name) {
  const size_t needed = npy_data_size(descr, shape, name);
  if (raw.size() != needed)
    fail_file(name, "array data has " + std::to_string(raw.size()) + " bytes, but its shape and dtype '" + descr +
                        "' need " + std::to_string(needed));
  return decode(descr, shape, fortran_order, raw.data(), name);
}

std::string encode_npy_data(const NpyArray& array) {
  const std::string what = "array of dtype '" + array.dtype + "'";
  const Codec& c = find_codec(array.dtype, what);
  if (array.data.size() != array.size())
    fail_file(what, "holds " + std::to_string(array.data.size()) + " values but its shape needs " +
                        std::to_string(array.size()));
  std::string raw;
  const size_t bad = c.encode(array.data, raw);
  if (bad != kNotFound)
    fail_file(what, "value " + std::to_string(array.data[bad]) + " at index " + std::to_string(bad) +
                        " does not fit the dtype");
  return raw;
}

NpyArray read_npy(const std::string& path) try {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_file(path, "cannot open (missing or unreadable)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_npy(buffer.str(), path);
} catch (const std::bad_alloc&) {
  fail_file(path, "out of memory reading it");
}

std::string npy_bytes(const std::string& descr, const std::vector<size_t>& shape, const std::string& data) {
  std::string dims;
  for (size_t d : shape) dims += std::to_string(d) + ",";
  if (shape.size() > 1) dims.pop_back();  // "(3,)" for 1-D, "(3,4)" otherwise
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const size_t unpadded = 10 + header.size() + 1;  // magic+version+len, header, newline
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string out(kMagic, 6);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>(header.size() >> 8));
  out += header;
  out += data;
  return out;
}

std::string npy_bytes(const NpyArray& array) { return npy_bytes(array.dtype, array.shape, encode_npy_data(array)); }

std::string npy_bytes_float32(const std::vector<size_t>& shape, const float* data) {
  size_t n = std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<size_t>());
  return npy_bytes("<f4", shape, std::string(reinterpret_cast<const char*>(data), n * sizeof(float)));
}

void write_npy_float32(const std::string& path, const std::vector<size_t>& shape, const float* data) {
  const std::string bytes = npy_bytes_float32(shape, data);
  write_file_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), bytes.size()); });
}

}  // namespace troupe
