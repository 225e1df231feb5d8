#pragma once
// NumPy .npy files (format 1.0-3.0): the exchange format for features, golden test data and
// motion arrays. Little-endian float32/float64/int8-64/uint8-64/bool, C or Fortran order.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace troupe {

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<double> data;  // values in C (row-major) order, whatever the file's order and dtype
  // NumPy type string the values were read from, or are to be written as ("<f4", "|b1", ...).
  std::string dtype = "<f8";

  size_t size() const;
};

// A shape as NumPy prints it: "(2, 6, 70)", "(5,)", "()". Sizes: any container of integers.
template <class Sizes>
std::string shape_text(const Sizes& sizes) {
  std::string text = "(";
  for (size_t i = 0; i < sizes.size(); ++i) text += (i ? ", " : "") + std::to_string(sizes[i]);
  return text + (sizes.size() == 1 ? ",)" : ")");
}

// Reads any supported .npy file; throws Error naming `path` on anything malformed.
NpyArray read_npy(const std::string& path);
// Parses .npy bytes already in memory (e.g. a member of an .npz); `name` is used in errors.
NpyArray parse_npy(const std::string& bytes, const std::string& name);

// Serializes C-order float32 data with the given shape to .npy bytes.
std::string npy_bytes_float32(const std::vector<size_t>& shape, const float* data);
// Writes C-order float32 data atomically.
void write_npy_float32(const std::string& path, const std::vector<size_t>& shape, const float* data);

// The building blocks of the functions above, for containers that store NumPy data their own
// way (.npz members, pickled ndarrays).

// The header of a .npy file and where its data starts.
struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<size_t> shape;
  size_t data_offset = 0;
};
NpyHeader parse_npy_header(const std::string& bytes, const std::string& name);

// Bytes per element of a supported dtype; throws Error naming `name` otherwise.
size_t npy_element_size(const std::string& descr, const std::string& name);
// Bytes the data of `shape` takes in dtype `descr`; throws Error naming `name` for an unsupported
// dtype or a shape whose size overflows (a hostile header).
size_t npy_data_size(const std::string& descr, const std::vector<size_t>& shape, const std::string& name);
// Decodes raw elements of dtype `descr` laid out in `shape` (column-major if `fortran_order`).
// `raw` must hold exactly the bytes the shape needs; throws Error naming `name` otherwise.
NpyArray decode_npy_data(const std::string& descr, const std::vector<size_t>& shape, bool fortran_order,
                         const std::string& raw, const std::string& name);
// Encodes `array.data` as raw C-order elements of `array.dtype`; throws Error if a value does not
// fit that dtype (e.g. 300 as uint8, 1.5 as an integer).
std::string encode_npy_data(const NpyArray& array);
// .npy bytes (format 1.0) for raw C-order `data` of dtype `descr` and the given shape.
std::string npy_bytes(const std::string& descr, const std::vector<size_t>& shape, const std::string& data);
// .npy bytes for an array, in its dtype.
std::string npy_bytes(const NpyArray& array);

}  // namespace troupe
