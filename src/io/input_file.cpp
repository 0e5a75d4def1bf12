#include "input_file.hpp"

#include <string>
#include <system_error>

#include "nde5d/core/error.hpp"

namespace nde5d::io {

namespace fs = std::filesystem;

void check_input_file(const fs::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) throw FileError(file, "no such file");
  if (ec) throw FileError(file, "cannot access: " + ec.message());
  if (fs::is_directory(status)) throw FileError(file, "is a directory, not a file");
  if (!fs::is_regular_file(status)) throw FileError(file, "not a regular file");
}

}  // namespace nde5d::io
