#include "atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "nde5d/core/error.hpp"

namespace nde5d::io {

namespace fs = std::filesystem;

namespace {

/// Closes a POSIX file descriptor on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }
  /// Closes now, so that a failing close (NFS, quota) is reported.
  bool close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd) == 0;
  }

 private:
  int fd_;
};

std::string errno_text() { return std::strerror(errno); }

}  // namespace

void replace_file(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  const std::string file = path.string();
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(file, "directory does not exist: " + dir.string());
  // The pid and a counter keep concurrent writers (threads or processes) of
  // the same target apart.
  static std::atomic<unsigned> counter{0};
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  try {
    write(tmp);
    // Without the sync, a crash soon after the rename can leave `path`
    // empty on ext4 and XFS; syncing one file we just wrote is cheap.
    Fd fd(::open(tmp.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0 || ::fsync(fd.get()) != 0 || !fd.close())
      throw FileError(file, "cannot sync the temporary file to disk: " + errno_text());
    fs::rename(tmp, path, ec);
    if (ec) throw FileError(file, "cannot move the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  replace_file(path, [&](const fs::path& tmp) {
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666));
    if (fd.get() < 0)
      throw FileError(path.string(), "cannot create a temporary file: " + errno_text());
    for (size_t done = 0; done < bytes.size();) {
      const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw FileError(path.string(), "write failed: " + errno_text());
      done += static_cast<size_t>(n);
    }
    if (!fd.close()) throw FileError(path.string(), "write failed: " + errno_text());
  });
}

}  // namespace nde5d::io
