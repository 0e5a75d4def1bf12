#include "nde5d/io/mesh_io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "mesh_repair.hpp"
#include "nde5d/core/error.hpp"
#include "quiet_open3d.hpp"

#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/TriangleMeshIO.h>
#include <open3d/utility/Logging.h>

// Who parses what, and why (measured on Open3D 0.16.1 as packaged by Debian):
//  - PLY and OFF: Open3D, after this file has checked the header against the
//    file size and walked the body once without allocating. The walk is what
//    keeps Open3D safe: its ear clipping indexes `vertices_` with unchecked
//    face indices and dereferences an empty index list (a face with 0 corners
//    is a segfault), and a PLY cut short inside the face block comes back as
//    "success, 0 faces".
//  - STL: parsed here. Open3D hands STL to assimp, whose vertex joining took
//    96 s and 14.5 GB for a 10M-triangle binary STL.
//  - OBJ: parsed here. Open3D's assimp path silently drops every polygon
//    with more than three corners, and its tinyobjloader path aborts the
//    process ("double free") on an out-of-range index.

namespace nde5d::io {
namespace {

/// Open3D's ear clipping is cubic in the corner count; no real mesh needs more.
constexpr std::uint64_t kMaxPolygonCorners = 1024;

std::string str(const std::filesystem::path& p) { return p.string(); }

// ---------------------------------------------------------------------------
// Read-only memory map of a whole file.

class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw FileError(str(path), std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const int err = errno;
      ::close(fd_);
      throw FileError(str(path), std::string("cannot stat: ") + std::strerror(err));
    }
    size_ = static_cast<size_t>(st.st_size);
    if (size_ == 0) {
      ::close(fd_);
      throw FileError(str(path), "file is empty (0 bytes)");
    }
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      ::close(fd_);
      throw FileError(str(path), std::string("cannot map: ") + std::strerror(err));
    }
    ::madvise(p, size_, MADV_SEQUENTIAL);
    data_ = static_cast<const char*>(p);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile() {
    ::munmap(const_cast<char*>(data_), size_);
    ::close(fd_);
  }
  [[nodiscard]] const char* data() const { return data_; }
  [[nodiscard]] size_t size() const { return size_; }

 private:
  int fd_ = -1;
  const char* data_ = nullptr;
  size_t size_ = 0;
};

// ---------------------------------------------------------------------------
// Small text-scanning helpers (whitespace = space, tab, CR, VT, FF).

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
bool is_space(char c) { return is_blank(c) || c == '\n'; }
/// rply separates ascii values by these four only.
bool is_ply_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

/// Parses a number at `p` (optional leading '+'); advances `p` past it.
template <class T>
bool parse_number(const char*& p, const char* end, T& value) {
  const char* q = p;
  if (q < end && *q == '+') ++q;
  auto [ptr, ec] = std::from_chars(q, end, value);
  if constexpr (std::is_floating_point_v<T>) {
    // Overflow and underflow: let strtod pick +-inf or the denormal/zero.
    if (ec == std::errc::result_out_of_range) {
      const std::string token(q, ptr);
      value = static_cast<T>(std::strtod(token.c_str(), nullptr));
      p = ptr;
      return true;
    }
  }
  if (ec != std::errc() || ptr == q) return false;
  p = ptr;
  return true;
}

/// One line of a text file, with a cursor.
struct Line {
  const char* p;
  const char* end;
  void skip_blanks() {
    while (p < end && is_blank(*p)) ++p;
  }
  bool at_end() {
    skip_blanks();
    return p >= end;
  }
  std::string_view word() {
    skip_blanks();
    const char* b = p;
    while (p < end && !is_blank(*p)) ++p;
    return {b, static_cast<size_t>(p - b)};
  }
  template <class T>
  bool number(T& v) {
    skip_blanks();
    return parse_number(p, end, v);
  }
};

/// Iterates the lines of [data, data + size), counting from 1.
class LineReader {
 public:
  LineReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  bool next(Line& line) {
    if (p_ >= end_) return false;
    const char* nl =
        static_cast<const char*>(std::memchr(p_, '\n', static_cast<size_t>(end_ - p_)));
    const char* e = nl ? nl : end_;
    line = Line{p_, e};
    p_ = nl ? nl + 1 : end_;
    ++number_;
    return true;
  }
  [[nodiscard]] size_t number() const { return number_; }
  [[nodiscard]] const char* position() const { return p_; }

 private:
  const char* p_;
  const char* end_;
  size_t number_ = 0;
};

bool is_printable_word(std::string_view w) {
  return std::all_of(w.begin(), w.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x21 && u < 0x7f;
  });
}

std::string shown(std::string_view w) {
  if (!is_printable_word(w)) return "binary data";
  if (w.size() > 40) return "'" + std::string(w.substr(0, 40)) + "...'";
  return "'" + std::string(w) + "'";
}

std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a
             ? std::numeric_limits<std::uint64_t>::max()
             : a + b;
}

// ---------------------------------------------------------------------------
// Open3D wrapper: quiet, and every failure becomes a FileError.

enum class Open3DFormat { Ply, Off };

RawMesh read_with_open3d(const std::filesystem::path& path, Open3DFormat format) {
  open3d::geometry::TriangleMesh o3d;
  bool ok = false;
  try {
    QuietOpen3D quiet;
    open3d::io::ReadTriangleMeshOptions options;
    options.print_progress = false;
    ok = format == Open3DFormat::Ply ? open3d::io::ReadTriangleMeshFromPLY(str(path), o3d, options)
                                     : open3d::io::ReadTriangleMeshFromOFF(str(path), o3d, options);
  } catch (const std::bad_alloc&) {
    throw FileError(str(path), "out of memory while reading the mesh");
  } catch (const std::exception& e) {
    throw FileError(str(path), std::string("cannot be parsed: ") + e.what());
  }
  if (!ok) throw FileError(str(path), "cannot be parsed (malformed file)");
  RawMesh raw;
  raw.vertices = std::move(o3d.vertices_);
  raw.triangles = std::move(o3d.triangles_);
  raw.vertices_in_file = raw.vertices.size();
  return raw;
}

// ---------------------------------------------------------------------------
// PLY: header, size check and a validating walk over the body.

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
  const std::string file = str(path);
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
/// Open3D will produce (a polygon of n corners gives n - 2).
size_t validate_ply_body(const std::filesystem::path& path, const PlyHeader& h, const char* data,
                         size_t size) {
  const std::string file = str(path);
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
    // Binary records of fixed size that nobody needs to look into: skip.
    if (binary && !has_list && !is_vertex) {
      const std::uint64_t have = static_cast<std::uint64_t>(end - p);
      if (sat_mul(el.count, record_bytes) > have)
        throw truncated(e, record_bytes ? have / record_bytes : 0);
      p += el.count * record_bytes;
      continue;
    }
    for (std::uint64_t r = 0; r < el.count; ++r) {
      for (size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& prop = el.properties[k];
        if (!prop.is_list) {
          const double v = value_of(e, r, prop.type);
          if (is_vertex && !std::isfinite(v) &&
              (static_cast<int>(k) == h.xyz[0] || static_cast<int>(k) == h.xyz[1] ||
               static_cast<int>(k) == h.xyz[2]))
            throw FileError(file, "vertex " + std::to_string(r) + " has a non-finite coordinate (" +
                                      prop.name + " = " + std::to_string(v) + ")");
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
          for (std::uint64_t j = 0; j < n; ++j) {
            const double idx = value_of(e, r, prop.type);
            if (!(idx >= 0.0 && idx < n_vertices))
              throw FileError(file, "face " + std::to_string(r) + " has vertex index " +
                                        std::to_string(static_cast<long long>(idx)) +
                                        " out of range (the file has " +
                                        std::to_string(static_cast<long long>(n_vertices)) +
                                        " vertices)");
          }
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

RawMesh read_ply(const std::filesystem::path& path) {
  size_t expected_triangles = 0;
  size_t expected_vertices = 0;
  {
    const MappedFile f(path);
    const PlyHeader h = parse_ply_header(path, f.data(), f.size());
    expected_triangles = validate_ply_body(path, h, f.data(), f.size());
    expected_vertices =
        static_cast<size_t>(h.elements[static_cast<size_t>(h.vertex_element)].count);
  }
  RawMesh raw = read_with_open3d(path, Open3DFormat::Ply);
  if (raw.triangles.size() != expected_triangles || raw.vertices.size() != expected_vertices)
    throw FileError(str(path), "Open3D read " + std::to_string(raw.vertices.size()) +
                                   " vertices and " + std::to_string(raw.triangles.size()) +
                                   " triangles, but the file holds " +
                                   std::to_string(expected_vertices) + " and " +
                                   std::to_string(expected_triangles) + " (truncated or corrupt)");
  return raw;
}

// ---------------------------------------------------------------------------
// OFF: checked line by line with the rules of Open3D's reader, then Open3D.

/// Next line that Open3D's OFF reader would look at: not blank, not '#'.
bool next_off_line(LineReader& lines, Line& line) {
  while (lines.next(line)) {
    line.skip_blanks();
    if (line.p < line.end && *line.p != '#') return true;
  }
  return false;
}

RawMesh read_off(const std::filesystem::path& path) {
  const std::string file = str(path);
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

// ---------------------------------------------------------------------------
// STL, binary or ASCII.

RawMesh read_stl(const std::filesystem::path& path) {
  const std::string file = str(path);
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
      for (int c = 0; c < 3; ++c) {
        if constexpr (std::endian::native == std::endian::big)
          for (int k = 0; k < 3; ++k) {
            std::uint32_t u;
            std::memcpy(&u, &xyz[3 * c + k], 4);
            u = __builtin_bswap32(u);
            std::memcpy(&xyz[3 * c + k], &u, 4);
          }
        raw.vertices[3 * t + static_cast<size_t>(c)] =
            Eigen::Vector3d(xyz[3 * c], xyz[3 * c + 1], xyz[3 * c + 2]);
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

// ---------------------------------------------------------------------------
// OBJ: v and f statements; polygons are fan-triangulated.

bool is_obj_keyword(std::string_view w) {
  static constexpr std::array<std::string_view, 36> kKnown = {
      "v",        "vt",   "vn",         "vp",       "f",      "fo",     "l",      "p",
      "g",        "o",    "s",          "mg",       "usemtl", "mtllib", "usemap", "maplib",
      "cstype",   "deg",  "bmat",       "step",     "curv",   "curv2",  "surf",   "parm",
      "trim",     "hole", "scrv",       "sp",       "end",    "con",    "bevel",  "c_interp",
      "d_interp", "lod",  "shadow_obj", "trace_obj"};
  return std::find(kKnown.begin(), kKnown.end(), w) != kKnown.end() || w == "ctech" || w == "stech";
}

RawMesh read_obj(const std::filesystem::path& path) {
  const std::string file = str(path);
  const MappedFile f(path);
  RawMesh raw;
  LineReader lines(f.data(), f.size());
  Line line{};
  size_t faces = 0;
  // Faces that refer to a vertex not yet defined; checked once all are read.
  struct Forward {
    size_t face, line;
    long long index;
  };
  std::vector<Forward> forward;
  std::vector<int> corners;
  while (lines.next(line)) {
    const std::string_view w = line.word();
    if (w.empty() || w[0] == '#') continue;
    const std::string where = "line " + std::to_string(lines.number()) + ": ";
    if (w == "v") {
      Eigen::Vector3d v;
      if (!line.number(v.x()) || !line.number(v.y()) || !line.number(v.z()))
        throw FileError(file, where + "malformed vertex (expected 'v x y z')");
      if (!v.allFinite())
        throw FileError(file, where + "vertex " + std::to_string(raw.vertices.size()) +
                                  " has a non-finite coordinate");
      if (raw.vertices.size() >= kMaxIndexable) throw FileError(file, "OBJ has too many vertices");
      raw.vertices.push_back(v);
    } else if (w == "f" || w == "fo") {
      corners.clear();
      const auto nv = static_cast<long long>(raw.vertices.size());
      while (!line.at_end()) {
        long long i = 0;
        const char* tok = line.p;
        if (!parse_number(line.p, line.end, i))
          throw FileError(file, where + "face " + std::to_string(faces) +
                                    ": bad vertex reference " + shown(Line{tok, line.end}.word()));
        // Skip "/vt/vn"; only positions matter here.
        while (line.p < line.end && !is_blank(*line.p)) {
          if (*line.p != '/' && !(*line.p >= '0' && *line.p <= '9') && *line.p != '-')
            throw FileError(file, where + "face " + std::to_string(faces) +
                                      ": bad vertex reference " +
                                      shown(Line{tok, line.end}.word()));
          ++line.p;
        }
        long long idx = i > 0 ? i - 1 : nv + i;
        if (i == 0 || idx < 0 || idx >= static_cast<long long>(kMaxIndexable))
          throw FileError(file, "face " + std::to_string(faces) + " (" +
                                    where.substr(0, where.size() - 2) + ") has vertex index " +
                                    std::to_string(i) + " out of range (" + std::to_string(nv) +
                                    " vertices so far)");
        if (idx >= nv) forward.push_back({faces, lines.number(), i});
        corners.push_back(static_cast<int>(idx));
      }
      if (corners.size() < 3)
        throw FileError(file, "face " + std::to_string(faces) + " (" +
                                  where.substr(0, where.size() - 2) + ") has " +
                                  std::to_string(corners.size()) + " vertices, a face needs 3");
      for (size_t k = 1; k + 1 < corners.size(); ++k)
        raw.triangles.emplace_back(corners[0], corners[k], corners[k + 1]);
      ++faces;
    } else if (!is_obj_keyword(w)) {
      if (!is_printable_word(w)) throw FileError(file, where + "binary data: not an OBJ file");
      // Unknown but printable statements are skipped, as most readers do.
    }
  }
  for (const Forward& fw : forward)
    if (fw.index > static_cast<long long>(raw.vertices.size()))
      throw FileError(file, "face " + std::to_string(fw.face) + " (line " +
                                std::to_string(fw.line) + ") has vertex index " +
                                std::to_string(fw.index) + " out of range (the file has " +
                                std::to_string(raw.vertices.size()) + " vertices)");
  raw.vertices_in_file = raw.vertices.size();
  return raw;
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

Mesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options,
               MeshReport* report) {
  const std::string file = str(path);
  if (!(std::isfinite(options.scale_to_m) && options.scale_to_m > 0.0))
    throw OptionError("scale_to_m",
                      "must be a positive finite number of metres per file unit, got " +
                          std::to_string(options.scale_to_m));
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) throw FileError(file, "no such file");
  if (ec) throw FileError(file, "cannot access: " + ec.message());
  if (std::filesystem::is_directory(status))
    throw FileError(file, "is a directory, not a mesh file");
  if (!std::filesystem::is_regular_file(status)) throw FileError(file, "not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(file, "cannot read the file size: " + ec.message());
  if (size == 0) throw FileError(file, "file is empty (0 bytes)");

  const std::string ext = lower_extension(path);
  MeshReport local;
  MeshReport& rep = report ? *report : local;
  rep = MeshReport{};
  try {
    RawMesh raw;
    if (ext == ".ply")
      raw = read_ply(path);
    else if (ext == ".off")
      raw = read_off(path);
    else if (ext == ".stl")
      raw = read_stl(path);
    else if (ext == ".obj")
      raw = read_obj(path);
    else
      throw FileError(
          file, (ext.empty() ? std::string("no file extension")
                             : "unsupported mesh format '" + path.extension().string() + "'") +
                    " (expected .ply, .obj, .stl or .off)");
    check_raw(path, raw);
    return repair(std::move(raw), options.scale_to_m, rep, path);
  } catch (const std::bad_alloc&) {
    throw FileError(file, "out of memory while reading the mesh");
  }
}

void write_mesh_ply(const Mesh& mesh, const std::filesystem::path& path) {
  const std::string file = str(path);
  const std::string bytes = to_ply(mesh);
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw FileError(file, std::string("cannot create a temporary file: ") + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw FileError(file, "write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw FileError(file, "cannot move the temporary file into place: " + ec.message());
  }
}

}  // namespace nde5d::io
