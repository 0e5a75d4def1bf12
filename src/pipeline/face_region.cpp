// A region given as faces of the part: the job's face numbers (mapped from
// the mesh file's numbering onto the repaired mesh) or a region mesh,
// resolved into each approach's face_mask before planning.

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <string>

#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/plan/face_region.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace {

// Faces [lo, hi] of the file, and where they were written (for errors).
struct FaceRange {
  long long lo = 0, hi = 0;
  std::string where;
};

long long face_number(std::string_view text, const std::string& file, size_t line) {
  long long v = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < 0)
    throw FileError(file, "line " + std::to_string(line) + ": '" + std::string(text) +
                              "' is not a face number (an integer >= 0, or a range a-b)");
  return v;
}

// A text file of face numbers: whitespace or commas between them, a-b for
// a range (both ends included), # to the end of a line a comment.
std::vector<FaceRange> read_faces_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = io::read_text_file(path);
  std::vector<FaceRange> out;
  size_t line = 1;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == ',') {
      ++i;
    } else {
      const size_t start = i;
      while (i < text.size() && std::string_view(" \t\r\n,#").find(text[i]) == std::string::npos)
        ++i;
      const std::string_view token(text.data() + start, i - start);
      const size_t dash = token.find('-', 1);
      FaceRange r;
      r.where = file + ": line " + std::to_string(line);
      r.lo = face_number(token.substr(0, dash), file, line);
      r.hi =
          dash == std::string_view::npos ? r.lo : face_number(token.substr(dash + 1), file, line);
      if (r.hi < r.lo)
        throw FileError(file, "line " + std::to_string(line) + ": the range '" +
                                  std::string(token) + "' runs backwards");
      out.push_back(std::move(r));
    }
  }
  if (out.empty()) throw FileError(file, "lists no face");
  return out;
}

// Marks the listed faces of the file on the mesh read from it.
std::vector<char> mark_listed(const std::vector<FaceRange>& ranges, const Mesh& part,
                              const io::MeshReport& read) {
  const auto in_file = static_cast<long long>(read.triangles_in_file);
  // Repairs removed degenerate and duplicate faces: a kept face's file number.
  std::vector<int> kept(static_cast<size_t>(in_file), -1);
  if (read.face_in_file.empty()) {
    for (size_t f = 0; f < part.triangles.size(); ++f) kept[f] = static_cast<int>(f);
  } else {
    for (size_t f = 0; f < read.face_in_file.size(); ++f)
      kept[static_cast<size_t>(read.face_in_file[f])] = static_cast<int>(f);
  }
  std::vector<char> mask(part.triangles.size(), 0);
  for (const FaceRange& r : ranges) {
    if (r.hi >= in_file)
      throw InputError(r.where + ": face " + std::to_string(r.hi) +
                       " is past the mesh file's last triangle (" + std::to_string(in_file - 1) +
                       ")");
    for (long long f = r.lo; f <= r.hi; ++f)
      if (const int k = kept[static_cast<size_t>(f)]; k >= 0) mask[static_cast<size_t>(k)] = 1;
  }
  return mask;
}

}  // namespace

bool needs_face_origins(const plan::PlanOptions& options) {
  return std::any_of(
      options.approaches.begin(), options.approaches.end(),
      [](const plan::Approach& a) { return !a.faces.empty() || !a.faces_file.empty(); });
}

void resolve_face_regions(plan::PlanOptions& options, const Mesh& part,
                          const io::MeshReport* read) {
  for (size_t i = 0; i < options.approaches.size(); ++i) {
    plan::Approach& a = options.approaches[i];
    if (!a.has_face_region()) continue;
    const std::string field = "plan.approaches[" + std::to_string(i) + "]";
    std::vector<char> mask;
    if (a.region_mesh) {
      const plan::RegionMesh& r = *a.region_mesh;
      const Mesh region = io::read_mesh(r.path, {units::length_scale(r.units)});
      mask = plan::faces_near(part, region, r.tolerance_m);
      if (std::find(mask.begin(), mask.end(), 1) == mask.end())
        throw OptionError(field + ".region_mesh",
                          fmt::format("no face of the part has its centroid within {:g} mm of "
                                      "{} (check its units, its placement and "
                                      "region_mesh.tolerance)",
                                      r.tolerance_m * 1e3, r.path.string()));
    } else {
      if (read == nullptr)
        throw OptionError(field + ".faces",
                          "numbers the faces of mesh.path, and there is no mesh file here");
      std::vector<FaceRange> ranges;
      if (!a.faces_file.empty()) {
        ranges = read_faces_file(a.faces_file);
      } else {
        for (size_t k = 0; k < a.faces.size(); ++k)
          ranges.push_back({a.faces[k], a.faces[k], field + ".faces[" + std::to_string(k) + "]"});
      }
      mask = mark_listed(ranges, part, *read);
      if (std::find(mask.begin(), mask.end(), 1) == mask.end())
        throw OptionError(field + ".faces",
                          "every face listed was degenerate or a duplicate, removed on reading");
    }
    a.face_mask = std::make_shared<const std::vector<char>>(std::move(mask));
  }
}

}  // namespace nde5d::pipeline
