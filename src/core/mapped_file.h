#pragma once
// A read-only memory map of a whole file, so a dataset cache larger than memory can be read
// without loading it: the kernel pages in what training touches.
#include <cstddef>
#include <string>

namespace troupe {

class MappedFile {
 public:
  MappedFile() = default;
  // Throws Error naming `path` when it cannot be opened or mapped.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const void* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  void release();
  void* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace troupe
