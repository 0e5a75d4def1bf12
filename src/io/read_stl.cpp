// STL, binary or ASCII.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "mapped_file.hpp"
#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "text_scanner.hpp"

namespace nde5d::io {

RawMesh read_stl(const std::filesystem::path& path) {
  const std::string file = path.string();
  const MappedFile f(path);
  const char* data = f.data();
  const size_t size = f.size();
  RawMesh raw;

  std::uint64_t declared = 0;
  if (size >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data + 80, 4);
    if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
    declared = n;
  }
  const bool size_matches = size >= 84 && 84 + 50 * declared == size;
  // "solid" starts an ASCII STL, but many binary writers start their header
  // with it too; real text has no NUL and no control bytes.
  size_t lead = 0;
  while (lead < size && is_space(data[lead])) ++lead;
  bool looks_ascii = size - lead >= 5 && std::memcmp(data + lead, "solid", 5) == 0;
  for (size_t i = 0; looks_ascii && i < std::min<size_t>(size, 512); ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c == 0 || (c < 0x20 && !is_space(static_cast<char>(c))) || c >= 0x80) looks_ascii = false;
  }

  if (size_matches) {
    if (declared == 0) throw FileError(file, "binary STL declares 0 triangles: no triangles");
    if (3 * declared > kMaxIndexable) throw FileError(file, "binary STL has too many triangles");
    const auto n = static_cast<size_t>(declared);
    raw.vertices.resize(3 * n);
    raw.triangles.resize(n);
    const char* p = data + 84;
    for (size_t t = 0; t < n; ++t, p += 50) {
      float xyz[9];
      std::memcpy(xyz, p + 12, sizeof xyz);
      for (size_t c = 0; c < 3; ++c) {
        if constexpr (std::endian::native == std::endian::big)
          for (size_t k = 0; k < 3; ++k) {
            std::uint32_t u;
            std::memcpy(&u, &xyz[3 * c + k], 4);
            u = __builtin_bswap32(u);
            std::memcpy(&xyz[3 * c + k], &u, 4);
          }
        raw.vertices[3 * t + c] = Eigen::Vector3d(xyz[3 * c], xyz[3 * c + 1], xyz[3 * c + 2]);
      }
      const int b = static_cast<int>(3 * t);
      raw.triangles[t] = Eigen::Vector3i(b, b + 1, b + 2);
    }
    raw.vertices_in_file = raw.vertices.size();
    return raw;
  }
  if (!looks_ascii) {
    if (size < 84)
      throw FileError(
          file, "not an STL file: " + std::to_string(size) +
                    " bytes is too short for a binary STL and it does not start with 'solid'");
    throw FileError(file, "binary STL header declares " + std::to_string(declared) +
                              " triangles, which need " + std::to_string(84 + 50 * declared) +
                              " bytes, but the file has " + std::to_string(size) +
                              " bytes (truncated or not an STL file)");
  }

  // ASCII: solid / facet normal / outer loop / vertex x3 / endloop / endfacet / endsolid.
  LineReader lines(data, size);
  Line line{};
  bool in_facet = false;
  int corners = 0;
  size_t facet_line = 0;
  while (lines.next(line)) {
    const std::string_view w = line.word();
    const std::string where = "line " + std::to_string(lines.number()) + ": ";
    if (w.empty() || w == "solid" || w == "endsolid") continue;
    if (w == "facet") {
      if (in_facet) throw FileError(file, where + "'facet' inside a facet (missing endfacet)");
      in_facet = true;
      corners = 0;
      facet_line = lines.number();
    } else if (w == "outer" || w == "endloop") {
      if (!in_facet) throw FileError(file, where + shown(w) + " outside a facet");
    } else if (w == "vertex") {
      if (!in_facet) throw FileError(file, where + "vertex outside a facet");
      Eigen::Vector3d v;
      if (!line.number(v.x()) || !line.number(v.y()) || !line.number(v.z()) || !line.at_end())
        throw FileError(file, where + "malformed vertex (expected 'vertex x y z')");
      if (!v.allFinite())
        throw FileError(file, where + "vertex " + std::to_string(raw.vertices.size()) +
                                  " has a non-finite coordinate");
      if (++corners > 3) throw FileError(file, where + "facet with more than 3 vertices");
      raw.vertices.push_back(v);
    } else if (w == "endfacet") {
      if (!in_facet) throw FileError(file, where + "endfacet without facet");
      if (corners != 3)
        throw FileError(file, "facet at line " + std::to_string(facet_line) + " has " +
                                  std::to_string(corners) + " vertices, expected 3");
      const int b = static_cast<int>(raw.vertices.size()) - 3;
      raw.triangles.emplace_back(b, b + 1, b + 2);
      in_facet = false;
      if (raw.vertices.size() > kMaxIndexable)
        throw FileError(file, "ASCII STL has too many triangles");
    } else {
      throw FileError(file, where + "unexpected " + shown(w) + " in an ASCII STL");
    }
  }
  if (in_facet)
    throw FileError(file, "ASCII STL is truncated inside the facet starting at line " +
                              std::to_string(facet_line));
  raw.vertices_in_file = raw.vertices.size();
  return raw;
}

}  // namespace nde5d::io
