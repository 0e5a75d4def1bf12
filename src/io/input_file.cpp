#include "input_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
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

std::vector<unsigned char> read_input_bytes(const fs::path& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(path.string(), "read failed");
  return bytes;
}

}  // namespace nde5d::io
