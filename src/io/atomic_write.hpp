#pragma once
// Private to io: every file io writes goes through here, so that no input,
// however malformed, and no failure half way leaves a half-written file
// (docs/architecture.md, "Errors"): a temporary beside the target, fsync, rename.

#include <filesystem>
#include <functional>
#include <string_view>

namespace nde5d::io {

/// Makes `path` the file that `write` produces, whole or not at all: `write`
/// is given a temporary name in the same folder and must create that file
/// (or throw); it is then synced to disk and renamed over `path`. On any
/// failure the temporary is removed and `path` is left as it was. Throws
/// FileError naming `path` if its folder does not exist, or if the sync or
/// the rename fails; rethrows what `write` throws.
void replace_file(const std::filesystem::path& path,
                  const std::function<void(const std::filesystem::path& tmp)>& write);

/// replace_file with a writer of `bytes`. Throws FileError naming `path`.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace nde5d::io
