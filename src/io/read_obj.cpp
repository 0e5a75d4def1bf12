// OBJ: v and f statements; polygons are fan-triangulated.

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "mapped_file.hpp"
#include "mesh_readers.hpp"
#include "nde5d/core/error.hpp"
#include "text_scanner.hpp"

namespace nde5d::io {
namespace {

bool is_obj_keyword(std::string_view w) {
  static constexpr std::array<std::string_view, 36> kKnown = {
      "v",        "vt",   "vn",         "vp",       "f",      "fo",     "l",      "p",
      "g",        "o",    "s",          "mg",       "usemtl", "mtllib", "usemap", "maplib",
      "cstype",   "deg",  "bmat",       "step",     "curv",   "curv2",  "surf",   "parm",
      "trim",     "hole", "scrv",       "sp",       "end",    "con",    "bevel",  "c_interp",
      "d_interp", "lod",  "shadow_obj", "trace_obj"};
  return std::find(kKnown.begin(), kKnown.end(), w) != kKnown.end() || w == "ctech" || w == "stech";
}

}  // namespace

RawMesh read_obj(const std::filesystem::path& path) {
  const std::string file = path.string();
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

}  // namespace nde5d::io
