// OFF: checked line by line with the rules of Open3D's reader, then Open3D.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "mapped_file.hpp"
#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "text_scanner.hpp"

namespace nde5d::io {
namespace {

/// Next line that Open3D's OFF reader would look at: not blank, not '#'.
bool next_off_line(LineReader& lines, Line& line) {
  while (lines.next(line)) {
    line.skip_blanks();
    if (line.p < line.end && *line.p != '#') return true;
  }
  return false;
}

}  // namespace

RawMesh read_off(const std::filesystem::path& path) {
  const std::string file = path.string();
  size_t expected_triangles = 0;
  {
    const MappedFile f(path);
    LineReader lines(f.data(), f.size());
    Line line{};
    if (!next_off_line(lines, line)) throw FileError(file, "not an OFF file (no header)");
    const std::string_view keyword = line.word();
    int values_per_vertex = 3;
    if (keyword == "OFF")
      values_per_vertex = 3;
    else if (keyword == "NOFF")
      values_per_vertex = 6;
    else if (keyword == "COFF")
      values_per_vertex = 7;
    else if (keyword == "CNOFF")
      values_per_vertex = 10;
    else
      throw FileError(file, "not an OFF file (header " + shown(keyword) +
                                ", expected OFF, NOFF, COFF or CNOFF)");
    if (!line.at_end())
      throw FileError(file, "line " + std::to_string(lines.number()) +
                                ": the OFF keyword must be alone on its line");
    long long nv = 0, nf = 0, ne = 0;
    if (!next_off_line(lines, line) || !line.number(nv) || !line.number(nf) || !line.number(ne))
      throw FileError(file,
                      "OFF counts line is missing or malformed (expected 'vertices faces edges')");
    if (nv <= 0 || nf <= 0)
      throw FileError(file, "OFF declares " + std::to_string(nv) + " vertices and " +
                                std::to_string(nf) + " faces: no triangles");
    if (static_cast<std::uint64_t>(nv) > kMaxIndexable ||
        static_cast<std::uint64_t>(nf) > kMaxIndexable)
      throw FileError(file, "OFF declares too many vertices or faces");
    // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line 8.
    const std::uint64_t need = sat_add(sat_mul(static_cast<std::uint64_t>(nv),
                                               2 * static_cast<std::uint64_t>(values_per_vertex)),
                                       sat_mul(static_cast<std::uint64_t>(nf), 8)) -
                               1;
    const auto have = static_cast<std::uint64_t>(f.data() + f.size() - lines.position());
    if (need > have)
      throw FileError(file, "OFF declares " + std::to_string(nv) + " vertices and " +
                                std::to_string(nf) + " faces, which need at least " +
                                std::to_string(need) + " bytes, but only " + std::to_string(have) +
                                " remain (truncated or corrupt)");
    for (long long v = 0; v < nv; ++v) {
      if (!next_off_line(lines, line))
        throw FileError(file, "OFF is truncated in the vertex block (vertex " + std::to_string(v) +
                                  " of " + std::to_string(nv) + ")");
      for (int k = 0; k < values_per_vertex; ++k) {
        double x = 0.0;
        if (!line.number(x))
          throw FileError(file, "line " + std::to_string(lines.number()) + ": vertex " +
                                    std::to_string(v) + " needs " +
                                    std::to_string(values_per_vertex) + " numbers");
        // Open3D parses floats: anything beyond float range fails there.
        if (k < 3 && !(std::isfinite(x) && std::abs(x) <= std::numeric_limits<float>::max()))
          throw FileError(file, "line " + std::to_string(lines.number()) + ": vertex " +
                                    std::to_string(v) + " has a non-finite coordinate");
      }
    }
    for (long long fi = 0; fi < nf; ++fi) {
      if (!next_off_line(lines, line))
        throw FileError(file, "OFF is truncated in the face block (face " + std::to_string(fi) +
                                  " of " + std::to_string(nf) + ")");
      long long n = 0;
      if (!line.number(n))
        throw FileError(file, "line " + std::to_string(lines.number()) + ": face " +
                                  std::to_string(fi) + " does not start with its vertex count");
      if (n < 3 || static_cast<std::uint64_t>(n) > kMaxPolygonCorners)
        throw FileError(file, "face " + std::to_string(fi) + " has " + std::to_string(n) +
                                  " vertices (a face needs 3 to " +
                                  std::to_string(kMaxPolygonCorners) + ")");
      for (long long j = 0; j < n; ++j) {
        long long idx = 0;
        if (!line.number(idx))
          throw FileError(file, "line " + std::to_string(lines.number()) + ": face " +
                                    std::to_string(fi) + " lists fewer than " + std::to_string(n) +
                                    " vertex indices");
        if (idx < 0 || idx >= nv)
          throw FileError(file, "face " + std::to_string(fi) + " has vertex index " +
                                    std::to_string(idx) + " out of range (the file has " +
                                    std::to_string(nv) + " vertices)");
      }
      expected_triangles += static_cast<size_t>(n - 2);
    }
  }
  RawMesh raw = read_with_open3d(path, Open3DFormat::Off);
  if (raw.triangles.size() != expected_triangles)
    throw FileError(file, "Open3D read " + std::to_string(raw.triangles.size()) +
                              " triangles, but the file holds " +
                              std::to_string(expected_triangles) + " (malformed polygon?)");
  return raw;
}

}  // namespace nde5d::io
