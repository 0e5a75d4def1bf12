#pragma once
// The .npy format's header (NumPy's NEP 1): what nde5d's .npy readers and
// writers share. Little-endian hosts only.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace nde5d::io {

struct NpyHeader {
  /// A plain dtype ('<f8', '|u1') or, for a structured array, the field list
  /// as written with its spaces removed: "[('x','<f8'),('kind','|u1')]".
  std::string descr;
  bool fortran = false;
  std::vector<size_t> shape;
  size_t data_offset = 0;  ///< where the values start
};

/// Reads the magic, version and header dict of a .npy file's bytes (the
/// whole file or its first bytes). Throws FileError naming `source` for a
/// file that is not a .npy or a header it cannot read.
NpyHeader parse_npy_header(std::string_view bytes, const std::string& source);

/// The magic, version 1.0 and header dict for `descr` (as it goes into the
/// dict: "'<f4'" or "[('x', '<f8'), ...]") and `shape` ("(3, 4)", "(5,)"),
/// padded so the values start on a 64-byte boundary.
std::string npy_header_bytes(std::string_view descr, std::string_view shape);

}  // namespace nde5d::io
