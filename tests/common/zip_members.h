#pragma once
// Writes zip archives member by member through libzip, deflated or stored, for tests that need
// archives our NpzWriter would never make: members whose .npy header and data disagree, or that
// inflate to far more than they take on disk. Targets that use it link PkgConfig::LIBZIP.
#include <zip.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace troupe::testing {

using ZipMembers = std::vector<std::pair<std::string, std::string>>;  // member name, bytes

inline void write_zip(const std::string& path, const ZipMembers& members, bool deflate) {
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (!zip) throw std::runtime_error("cannot create " + path);
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(zip, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(zip, name.c_str(), source, 0);
    if (index < 0 || zip_set_file_compression(zip, static_cast<zip_uint64_t>(index),
                                              deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 9) != 0) {
      zip_discard(zip);
      throw std::runtime_error("cannot add " + name + " to " + path);
    }
  }
  if (zip_close(zip) != 0) throw std::runtime_error("cannot write " + path);
}

}  // namespace troupe::testing
