#pragma once
// NumPy .npz archives: a zip of .npy members, the format of motion exports and the other
// multi-array files Troupe exchanges with Python tools.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/npy.h"

namespace troupe {

// The members of an .npz, by name without the ".npy" suffix. np.savez stores a Python str as a
// 0-d unicode array ('<U…'); those members are in `strings`, as UTF-8, and all others in `arrays`.
struct Npz {
  std::string path;
  std::map<std::string, NpyArray> arrays;
  std::map<std::string, std::string> strings;

  // Throw an Error naming the file and the member when it is absent.
  const NpyArray& array(const std::string& name) const;
  const std::string& string(const std::string& name) const;
};

// The array data an archive may hold in all by default (the members' shapes times their element
// sizes): above the 835 MB of a 12-minute motion.npz of 64 dancers, and a bound on what a hostile
// file can cost.
constexpr size_t kNpzMaxBytes = size_t{1} << 30;

// Reads any archive np.savez or np.savez_compressed writes; throws Error naming `path` on a
// missing file, a broken zip, a member that is not a supported .npy, more than `max_bytes` of
// array data (checked against each member's header before it is inflated) or memory running out.
Npz read_npz(const std::string& path, size_t max_bytes = kNpzMaxBytes);

// Reads every member of the zip archive at `path` to its end, so that libzip checks each
// member's CRC-32. Throws Error naming the file when the archive does not open, a member does not
// read back whole, or the members hold more than `max_bytes`. For archives handed to a reader
// that trusts them: libtorch's checkpoint loader crashes on some corrupt ones.
void check_zip_integrity(const std::string& path, size_t max_bytes);

// Collects members, then writes an uncompressed archive that np.load reads.
class NpzWriter {
 public:
  void add(const std::string& name, const NpyArray& array);  // in array.dtype
  void add_float32(const std::string& name, const std::vector<size_t>& shape, const float* data);
  void add_int64(const std::string& name, int64_t value);             // 0-d, as np.savez(fps=30)
  void add_string(const std::string& name, const std::string& utf8);  // 0-d '<U…', as np.savez(up='z')
  // Writes atomically; throws Error naming `path` on failure.
  void write(const std::string& path) const;

 private:
  void add_npy(const std::string& name, std::string npy);
  std::vector<std::pair<std::string, std::string>> members_;  // member file name, .npy bytes
};

}  // namespace troupe
