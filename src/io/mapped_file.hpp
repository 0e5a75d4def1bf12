#pragma once
// Private to io: the mesh readers walk a whole file before Open3D sees it;
// a read-only map lets them do so without copying gigabytes.

#include <cstddef>
#include <filesystem>

namespace nde5d::io {

/// Read-only memory map of a whole file.
class MappedFile {
 public:
  /// Throws FileError naming `path` if it cannot be opened, stat'ed or
  /// mapped, or if it is empty.
  explicit MappedFile(const std::filesystem::path& path);
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();
  [[nodiscard]] const char* data() const { return data_; }
  [[nodiscard]] size_t size() const { return size_; }

 private:
  int fd_ = -1;
  const char* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace nde5d::io
