// Shared by the fuzz targets (docs/fuzzing.md): the input as a file on disk,
// and as a robot program's files.

#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <string_view>
#include <system_error>

namespace nde5d::fuzz {

/// This process's scratch folder ($TMPDIR or /tmp, nde5d-fuzz-<pid>; each of
/// libFuzzer's -fork and -jobs workers has its own), made once and removed when the process exits
/// normally.
inline const std::filesystem::path& scratch_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      const char* tmp = std::getenv("TMPDIR");
      path = (tmp != nullptr && *tmp != '\0') ? tmp : "/tmp";
      path /= "nde5d-fuzz-" + std::to_string(::getpid());
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// Writes `bytes` to `name` in the scratch folder and returns its path.
inline std::filesystem::path write_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  return path;
}

/// With NDE5D_FUZZ_VERBOSE set, prints the refusal (to see which seeds the
/// reader accepts); otherwise says nothing, as libFuzzer runs millions.
inline void refused(const std::exception& e) {
  static const bool verbose = std::getenv("NDE5D_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::cerr << "refused: " << e.what() << "\n";
}

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A program's files from one input: a line `==> NAME <==` starts the file
/// NAME (as `head` prints several files); text before the first such line
/// is the file `first`.
inline std::map<std::string, std::string> split_files(std::string_view text,
                                                      const std::string& first) {
  std::map<std::string, std::string> files;
  std::string name = first;
  std::string body;
  bool has_body = false;
  auto flush = [&] {
    if (has_body) files[name] += body;
    body.clear();
  };
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    const std::size_t next = end == std::string_view::npos ? text.size() : end + 1;
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    if (line.size() > 8 && line.substr(0, 4) == "==> " && line.substr(line.size() - 4) == " <==") {
      flush();
      name = std::string(line.substr(4, line.size() - 8));
      has_body = true;
    } else {
      body += text.substr(start, next - start);
      has_body = true;
    }
    start = next;
  }
  flush();
  return files;
}

}  // namespace nde5d::fuzz
