// PLY: header, size check and a validating walk over the body, then Open3D.

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mapped_file.hpp"
#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "text_scanner.hpp"

namespace nde5d::io {
namespace {

/// rply separates ascii values by these four only.
bool is_ply_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parse_ply_type(std::string_view s, PlyType& t) {
  static constexpr std::array<std::pair<std::string_view, PlyType>, 16> kNames = {{
      {"char", PlyType::Int8},
      {"int8", PlyType::Int8},
      {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},
      {"short", PlyType::Int16},
      {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},
      {"uint16", PlyType::UInt16},
      {"int", PlyType::Int32},
      {"int32", PlyType::Int32},
      {"uint", PlyType::UInt32},
      {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},
      {"float32", PlyType::Float32},
      {"double", PlyType::Float64},
      {"float64", PlyType::Float64},
  }};
  for (const auto& [name, type] : kNames)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool ply_type_is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

/// Inclusive range of an integer PLY type.
std::pair<long long, long long> ply_int_range(PlyType t) {
  switch (t) {
    case PlyType::Int8:
      return {-128, 127};
    case PlyType::UInt8:
      return {0, 255};
    case PlyType::Int16:
      return {-32768, 32767};
    case PlyType::UInt16:
      return {0, 65535};
    case PlyType::Int32:
      return {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()};
    default:
      return {0, std::numeric_limits<std::uint32_t>::max()};
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  ///< item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;
  int vertex_element = -1;
  int face_element = -1;
  int face_property = -1;    ///< the vertex_indices (or vertex_index) list
  std::array<int, 3> xyz{};  ///< property indices of x, y, z in the vertex element
};

PlyHeader parse_ply_header(const std::filesystem::path& path, const char* data, size_t size) {
  const std::string file = path.string();
  if (size < 4 || std::memcmp(data, "ply", 3) != 0 || (data[3] != '\n' && data[3] != '\r'))
    throw FileError(file, "not a PLY file (it does not start with 'ply')");
  PlyHeader h;
  bool has_format = false, has_end = false;
  LineReader lines(data, size);
  Line line{};
  lines.next(line);  // "ply"
  while (lines.next(line)) {
    const std::string where = "header line " + std::to_string(lines.number()) + ": ";
    const std::string_view keyword = line.word();
    if (keyword == "end_header") {
      has_end = true;
      break;
    }
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      const std::string_view f = line.word();
      if (f == "ascii")
        h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian")
        h.format = PlyFormat::BinaryLittleEndian;
      else if (f == "binary_big_endian")
        h.format = PlyFormat::BinaryBigEndian;
      else
        throw FileError(file, where + "unknown PLY format " + shown(f));
      if (line.word() != "1.0" || !line.at_end())
        throw FileError(
            file, where + "unsupported PLY version (expected 'format " + std::string(f) + " 1.0')");
      has_format = true;
    } else if (keyword == "element") {
      PlyElement e;
      e.name = std::string(line.word());
      if (e.name.empty() || !line.number(e.count) || !line.at_end())
        throw FileError(file, where + "malformed element line (expected 'element <name> <count>')");
      h.elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (h.elements.empty()) throw FileError(file, where + "property before any element");
      PlyProperty prop;
      std::string_view t = line.word();
      if (t == "list") {
        prop.is_list = true;
        if (!parse_ply_type(line.word(), prop.count_type) ||
            !parse_ply_type(line.word(), prop.type))
          throw FileError(file, where + "malformed list property (unknown type)");
        if (!ply_type_is_integer(prop.count_type))
          throw FileError(file, where + "a list count must have an integer type");
      } else if (!parse_ply_type(t, prop.type)) {
        throw FileError(file, where + "unknown property type " + shown(t));
      }
      prop.name = std::string(line.word());
      if (prop.name.empty() || !line.at_end())
        throw FileError(file, where + "malformed property line");
      h.elements.back().properties.push_back(std::move(prop));
    } else {
      throw FileError(file, where + "unexpected " + shown(keyword) + " in the PLY header");
    }
  }
  if (!has_end) throw FileError(file, "PLY header has no end_header line (truncated or corrupt)");
  if (!has_format) throw FileError(file, "PLY header has no format line");
  h.data_offset = static_cast<size_t>(lines.position() - data);

  for (size_t i = 0; i < h.elements.size(); ++i) {
    if (h.vertex_element < 0 && h.elements[i].name == "vertex")
      h.vertex_element = static_cast<int>(i);
    if (h.face_element < 0 && h.elements[i].name == "face") h.face_element = static_cast<int>(i);
  }
  if (h.vertex_element < 0) throw FileError(file, "PLY has no vertex element");
  const PlyElement& ve = h.elements[static_cast<size_t>(h.vertex_element)];
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    h.xyz[static_cast<size_t>(a)] = -1;
    for (size_t k = 0; k < ve.properties.size(); ++k)
      if (ve.properties[k].name == axes[a]) {
        if (ve.properties[k].is_list)
          throw FileError(file, std::string("PLY vertex property ") + axes[a] + " is a list");
        h.xyz[static_cast<size_t>(a)] = static_cast<int>(k);
        break;
      }
    if (h.xyz[static_cast<size_t>(a)] < 0)
      throw FileError(file, std::string("PLY vertex element has no ") + axes[a] + " property");
  }
  if (ve.count == 0) throw FileError(file, "PLY declares 0 vertices: no triangles");
  if (ve.count > kMaxIndexable)
    throw FileError(file, "PLY declares " + std::to_string(ve.count) +
                              " vertices, more than a mesh index can address");
  if (h.face_element < 0)
    throw FileError(file,
                    "PLY has no face element: it is a point cloud, not a mesh (no triangles)");
  const PlyElement& fe = h.elements[static_cast<size_t>(h.face_element)];
  // Open3D reads "vertex_indices", else "vertex_index".
  for (const char* name : {"vertex_indices", "vertex_index"}) {
    for (size_t k = 0; k < fe.properties.size() && h.face_property < 0; ++k)
      if (fe.properties[k].name == name) h.face_property = static_cast<int>(k);
    if (h.face_property >= 0) break;
  }
  if (h.face_property < 0) throw FileError(file, "PLY face element has no vertex_indices property");
  if (!fe.properties[static_cast<size_t>(h.face_property)].is_list)
    throw FileError(file, "PLY face property vertex_indices is not a list");
  if (fe.count == 0) throw FileError(file, "PLY declares 0 faces: no triangles");
  if (fe.count > kMaxIndexable)
    throw FileError(file, "PLY declares " + std::to_string(fe.count) + " faces, too many");

  // The declared counts must fit the bytes that follow the header. This is
  // what stops Open3D from allocating 2e9 vertices for a 300-byte file.
  const bool binary = h.format != PlyFormat::Ascii;
  const std::uint64_t have = size - h.data_offset;
  std::uint64_t need = 0;
  for (size_t i = 0; i < h.elements.size(); ++i) {
    const PlyElement& e = h.elements[i];
    std::uint64_t record = 0;  // bytes (binary) or values (ascii)
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      const bool is_face_list =
          static_cast<int>(i) == h.face_element && static_cast<int>(k) == h.face_property;
      if (binary)
        record += p.is_list
                      ? ply_type_size(p.count_type) + (is_face_list ? 3 * ply_type_size(p.type) : 0)
                      : ply_type_size(p.type);
      else
        record += is_face_list ? 4 : 1;
    }
    // An ascii value takes at least one character and one separator (the
    // very last one may end the file).
    need = sat_add(need, sat_mul(e.count, binary ? record : 2 * record));
    if ((binary || need == 0 ? need : need - 1) > have) {
      const std::string block = static_cast<int>(i) == h.vertex_element ? "vertex"
                                : static_cast<int>(i) == h.face_element ? "face"
                                                                        : "'" + e.name + "'";
      throw FileError(file, "PLY is truncated in the " + block + " block: the header declares " +
                                std::to_string(ve.count) + " vertices and " +
                                std::to_string(fe.count) + " faces, which need at least " +
                                std::to_string(need) + " bytes, but only " + std::to_string(have) +
                                " bytes follow the header");
    }
  }
  return h;
}

/// Reads one binary value as a double (exact for every integer PLY type).
double read_binary(const unsigned char* p, PlyType t, bool swap) {
  unsigned char b[8];
  const size_t n = ply_type_size(t);
  if (swap)
    for (size_t i = 0; i < n; ++i) b[i] = p[n - 1 - i];
  else
    std::memcpy(b, p, n);
  switch (t) {
    case PlyType::Int8:
      return static_cast<double>(static_cast<std::int8_t>(b[0]));
    case PlyType::UInt8:
      return static_cast<double>(b[0]);
    case PlyType::Int16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::UInt16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::Int32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::UInt32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::Float32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::Float64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

/// Walks a PLY body the way rply will, checking what Open3D does not: every
/// record present, each face with 3..kMaxPolygonCorners corners and indices
/// in range, finite vertex coordinates. Returns the number of triangles
/// Open3D will produce (a polygon of n corners gives n - 2). With `mesh`,
/// the walk also keeps the vertices and triangles it reads, and clears
/// `mesh` to null at the first polygon (Open3D's ear clipping reads those).
size_t validate_ply_body(const std::filesystem::path& path, const PlyHeader& h, const char* data,
                         size_t size, RawMesh*& mesh) {
  const std::string file = path.string();
  const double n_vertices =
      static_cast<double>(h.elements[static_cast<size_t>(h.vertex_element)].count);
  size_t triangles = 0;
  const bool binary = h.format != PlyFormat::Ascii;
  const bool swap =
      (h.format == PlyFormat::BinaryBigEndian) != (std::endian::native == std::endian::big);
  const char* p = data + h.data_offset;
  const char* const end = data + size;

  auto truncated = [&](size_t e, std::uint64_t r) -> FileError {
    const PlyElement& el = h.elements[e];
    std::string what = static_cast<int>(e) == h.vertex_element ? "vertex"
                       : static_cast<int>(e) == h.face_element ? "face"
                                                               : "'" + el.name + "'";
    return FileError(file, "PLY is truncated in the " + what + " block (" + what + " " +
                               std::to_string(r) + " of " + std::to_string(el.count) + ")");
  };
  auto out_of_range = [&](std::uint64_t r, double idx) {
    return FileError(file, "face " + std::to_string(r) + " has vertex index " +
                               std::to_string(static_cast<long long>(idx)) +
                               " out of range (the file has " +
                               std::to_string(static_cast<long long>(n_vertices)) + " vertices)");
  };
  // ASCII: next whitespace-separated token as a number of type t.
  auto ascii_value = [&](size_t e, std::uint64_t r, PlyType t, double& value) {
    while (p < end && is_ply_space(*p)) ++p;
    if (p >= end) throw truncated(e, r);
    const char* tok = p;
    while (p < end && !is_ply_space(*p)) ++p;
    const char* q = tok;
    bool ok;
    if (ply_type_is_integer(t)) {
      long long v = 0;
      ok = parse_number(q, p, v);
      const auto [lo, hi] = ply_int_range(t);
      ok = ok && v >= lo && v <= hi;
      value = static_cast<double>(v);
    } else {
      ok = parse_number(q, p, value);
    }
    if (!ok || q != p)
      throw FileError(file, "PLY " + h.elements[e].name + " " + std::to_string(r) + ": bad value " +
                                shown(std::string_view(tok, static_cast<size_t>(p - tok))));
  };
  auto value_of = [&](size_t e, std::uint64_t r, PlyType t) {
    double v = 0.0;
    if (binary) {
      const size_t n = ply_type_size(t);
      if (static_cast<size_t>(end - p) < n) throw truncated(e, r);
      v = read_binary(reinterpret_cast<const unsigned char*>(p), t, swap);
      p += n;
    } else {
      ascii_value(e, r, t, v);
    }
    return v;
  };

  if (mesh) {
    mesh->vertices.resize(static_cast<size_t>(n_vertices));
    if (h.face_element >= 0)
      mesh->triangles.reserve(
          static_cast<size_t>(h.elements[static_cast<size_t>(h.face_element)].count));
  }
  std::uint64_t first_face = 0;  // faces the fast path below has read
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    const bool is_vertex = static_cast<int>(e) == h.vertex_element;
    const bool is_face = static_cast<int>(e) == h.face_element;
    bool has_list = false;
    size_t record_bytes = 0;
    for (const PlyProperty& prop : el.properties) {
      has_list |= prop.is_list;
      record_bytes += ply_type_size(prop.type);
    }
    // The common binary layout, read without a type switch per value:
    // fixed-size vertex records, faces of a byte count and 32-bit indices.
    if (binary && !swap && is_vertex && !has_list) {
      const std::uint64_t have = static_cast<std::uint64_t>(end - p);
      if (sat_mul(el.count, record_bytes) > have)
        throw truncated(e, record_bytes ? have / record_bytes : 0);
      std::array<size_t, 3> offset{};
      for (size_t k = 0, at = 0; k < el.properties.size();
           at += ply_type_size(el.properties[k].type), ++k)
        for (size_t a = 0; a < 3; ++a)
          if (static_cast<int>(k) == h.xyz[a]) offset[a] = at;
      for (std::uint64_t r = 0; r < el.count; ++r, p += record_bytes)
        for (size_t a = 0; a < 3; ++a) {
          const PlyProperty& prop = el.properties[static_cast<size_t>(h.xyz[a])];
          const double v =
              read_binary(reinterpret_cast<const unsigned char*>(p + offset[a]), prop.type, false);
          if (!std::isfinite(v))
            throw FileError(file, "vertex " + std::to_string(r) + " has a non-finite coordinate (" +
                                      prop.name + " = " + std::to_string(v) + ")");
          if (mesh) mesh->vertices[static_cast<size_t>(r)][static_cast<int>(a)] = v;
        }
      continue;
    }
    const PlyProperty* list = is_face && el.properties.size() == 1 ? &el.properties[0] : nullptr;
    if (binary && !swap && list && list->is_list &&
        (list->count_type == PlyType::UInt8 || list->count_type == PlyType::Int8) &&
        (list->type == PlyType::Int32 || list->type == PlyType::UInt32)) {
      const bool is_signed = list->type == PlyType::Int32;
      for (std::uint64_t r = 0; r < el.count; ++r) {
        if (end - p < 1) throw truncated(e, r);
        if (static_cast<unsigned char>(*p) != 3) break;  // the walk below reads it and the rest
        if (end - p < 13) throw truncated(e, r);
        std::array<std::uint32_t, 3> corner{};
        std::memcpy(corner.data(), p + 1, 12);
        for (size_t j = 0; j < 3; ++j) {
          const double idx = is_signed ? static_cast<double>(static_cast<std::int32_t>(corner[j]))
                                       : static_cast<double>(corner[j]);
          if (!(idx >= 0.0 && idx < n_vertices)) throw out_of_range(r, idx);
        }
        if (mesh)
          mesh->triangles.emplace_back(static_cast<int>(corner[0]), static_cast<int>(corner[1]),
                                       static_cast<int>(corner[2]));
        ++triangles;
        p += 13;
        ++first_face;
      }
    }
    // Binary records of fixed size that nobody needs to look into: skip.
    if (binary && !has_list && !is_vertex) {
      const std::uint64_t have = static_cast<std::uint64_t>(end - p);
      if (sat_mul(el.count, record_bytes) > have)
        throw truncated(e, record_bytes ? have / record_bytes : 0);
      p += el.count * record_bytes;
      continue;
    }
    for (std::uint64_t r = is_face ? first_face : 0; r < el.count; ++r) {
      for (size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& prop = el.properties[k];
        if (!prop.is_list) {
          const double v = value_of(e, r, prop.type);
          if (is_vertex && !std::isfinite(v) &&
              (static_cast<int>(k) == h.xyz[0] || static_cast<int>(k) == h.xyz[1] ||
               static_cast<int>(k) == h.xyz[2]))
            throw FileError(file, "vertex " + std::to_string(r) + " has a non-finite coordinate (" +
                                      prop.name + " = " + std::to_string(v) + ")");
          if (mesh && is_vertex)
            for (int a = 0; a < 3; ++a)
              if (static_cast<int>(k) == h.xyz[static_cast<size_t>(a)])
                mesh->vertices[static_cast<size_t>(r)][a] = v;
          continue;
        }
        const double count = value_of(e, r, prop.count_type);
        if (count < 0)
          throw FileError(file,
                          "PLY " + el.name + " " + std::to_string(r) + ": negative list length");
        const auto n = static_cast<std::uint64_t>(count);
        const bool is_index_list = is_face && static_cast<int>(k) == h.face_property;
        if (is_index_list) {
          if (n < 3 || n > kMaxPolygonCorners)
            throw FileError(file, "face " + std::to_string(r) + " has " + std::to_string(n) +
                                      " vertices (a face needs 3 to " +
                                      std::to_string(kMaxPolygonCorners) + ")");
          triangles += static_cast<size_t>(n - 2);
          if (n != 3) mesh = nullptr;
          Eigen::Vector3i corners;
          for (std::uint64_t j = 0; j < n; ++j) {
            const double idx = value_of(e, r, prop.type);
            if (j < 3) corners[static_cast<int>(j)] = static_cast<int>(idx);
            if (!(idx >= 0.0 && idx < n_vertices)) throw out_of_range(r, idx);
          }
          if (mesh) mesh->triangles.push_back(corners);
        } else if (binary) {
          const std::uint64_t bytes = sat_mul(n, ply_type_size(prop.type));
          if (bytes > static_cast<std::uint64_t>(end - p)) throw truncated(e, r);
          p += bytes;
        } else {
          for (std::uint64_t j = 0; j < n; ++j) (void)value_of(e, r, prop.type);
        }
      }
    }
  }
  return triangles;
}

}  // namespace

RawMesh read_ply(const std::filesystem::path& path) {
  size_t expected_triangles = 0;
  size_t expected_vertices = 0;
  RawMesh raw;
  {
    const MappedFile f(path);
    const PlyHeader h = parse_ply_header(path, f.data(), f.size());
    // A binary file of triangles is read by the walk itself, at the speed of
    // its bytes; Open3D reads ASCII and polygons (its ear clipping).
    RawMesh* own = h.format != PlyFormat::Ascii ? &raw : nullptr;
    expected_triangles = validate_ply_body(path, h, f.data(), f.size(), own);
    expected_vertices =
        static_cast<size_t>(h.elements[static_cast<size_t>(h.vertex_element)].count);
    if (own) {
      raw.vertices_in_file = raw.vertices.size();
      return raw;
    }
  }
  raw = RawMesh{};
  raw = read_with_open3d(path, Open3DFormat::Ply);
  if (raw.triangles.size() != expected_triangles || raw.vertices.size() != expected_vertices)
    throw FileError(path.string(),
                    "Open3D read " + std::to_string(raw.vertices.size()) + " vertices and " +
                        std::to_string(raw.triangles.size()) + " triangles, but the file holds " +
                        std::to_string(expected_vertices) + " and " +
                        std::to_string(expected_triangles) + " (truncated or corrupt)");
  return raw;
}

}  // namespace nde5d::io
