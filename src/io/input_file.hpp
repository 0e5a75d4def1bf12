#pragma once
// Private to io: the check every image and YAML reader makes before opening.

#include <filesystem>
#include <vector>

namespace nde5d::io {

/// Throws FileError naming `path` unless it is an existing regular file
/// (not found, not accessible, a directory, or another kind of file).
void check_input_file(const std::filesystem::path& path);

/// The whole file, after check_input_file. Throws FileError naming `path`
/// if it cannot be opened or read (an empty file is returned empty).
std::vector<unsigned char> read_input_bytes(const std::filesystem::path& path);

}  // namespace nde5d::io
