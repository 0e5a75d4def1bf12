// The NDE image as PLY: binary, so ten million readings stay a few hundred
// megabytes, with every scalar as a named property CloudCompare and MeshLab
// show as a scalar field.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <set>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/formats.hpp"

namespace nde5d::nde {

namespace {

static_assert(std::endian::native == std::endian::little,
              "PLY output assumes a little-endian host");

template <class T>
void put(std::string& out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out.append(b, sizeof(T));
}

std::string ply_word(const std::string& name) {
  std::string w = name;
  for (char& c : w)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
  return w.empty() ? "_" : w;
}

}  // namespace

std::string nde_points_ply_header(const std::vector<std::string>& channels, size_t count,
                                  bool with_element, bool fixed_length) {
  std::set<std::string> taken = {"x",     "y",           "z",       "nx",   "ny",
                                 "nz",    "red",         "green",   "blue", "t",
                                 "value", "uncertainty", "segment", "row",  "element"};
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment nde5d NDE points\n";
  out += "element vertex " + std::to_string(count) + "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"})
    out += std::string("property float ") + p + "\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "property double t\nproperty float value\n";
  for (const std::string& c : channels) {
    std::string w = ply_word(c);
    while (taken.count(w)) w = "ch_" + w;
    taken.insert(w);
    out += "property float " + w + "\n";
  }
  out += "property float uncertainty\nproperty int segment\nproperty int row\n";
  if (with_element) out += "property int element\n";
  if (fixed_length) {
    // The first comment line is padded so that any count up to 20 digits
    // gives a header of the same length.
    const size_t at = out.find(" NDE points") + 11;
    out.insert(at, 20 - std::to_string(count).size(), ' ');
  }
  return out + "end_header\n";
}

size_t nde_points_record_bytes(size_t channels, bool with_element) {
  return 51 + 4 * channels + (with_element ? 4 : 0);
}

void recolour_nde_points(char* records, size_t count, size_t record_bytes, const Normalization& n,
                         const ValueRange& range) {
  constexpr size_t kColour = 24, kValue = 35;  // x..nz, then rgb; t, then value
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t k = r.begin(); k < r.end(); ++k) {
                        char* rec = records + k * record_bytes;
                        float value = 0;
                        std::memcpy(&value, rec + kValue, sizeof value);
                        const Rgb c = colour(n, range, value);
                        std::memcpy(rec + kColour, c.data(), 3);
                      }
                    });
}

void append_nde_points(std::string& out, const NdeImage& chunk, const Normalization& n,
                       const ValueRange& range) {
  // Fixed-size records, encoded in parallel blocks at their offsets.
  const size_t nc = chunk.channels.size();
  const size_t record = nde_points_record_bytes(nc, chunk.is_array);
  const size_t at = out.size();
  out.resize(at + chunk.points.size() * record);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunk.points.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      std::string rec;
                      for (size_t k = r.begin(); k < r.end(); ++k) {
                        const NdePoint& p = chunk.points[k];
                        rec.clear();
                        for (int a = 0; a < 3; ++a) put(rec, static_cast<float>(p.position[a]));
                        for (int a = 0; a < 3; ++a) put(rec, static_cast<float>(p.normal[a]));
                        // By the value as stored, as recolour_nde_points colours it.
                        for (std::uint8_t c : colour(n, range, static_cast<float>(p.value)))
                          put(rec, c);
                        put(rec, p.t_s);
                        put(rec, static_cast<float>(p.value));
                        for (size_t c = 0; c < nc; ++c)
                          put(rec, static_cast<float>(chunk.channel_values[k * nc + c]));
                        put(rec, static_cast<float>(p.uncertainty_m));
                        put(rec, static_cast<std::int32_t>(p.segment));
                        put(rec, static_cast<std::int32_t>(p.row));
                        if (chunk.is_array) put(rec, static_cast<std::int32_t>(p.element));
                        NDE5D_ASSERT(rec.size() == record);
                        std::memcpy(out.data() + at + k * record, rec.data(), record);
                      }
                    });
}

std::string nde_points_ply(const NdeImage& image, const Normalization& n, const ValueRange& range) {
  std::string out = nde_points_ply_header(image.channels, image.points.size(), image.is_array);
  append_nde_points(out, image, n, range);
  return out;
}

size_t nde_volume_count(const NdeImage& chunk, size_t depth_channel) {
  size_t count = 0;
  const size_t nc = chunk.channels.size();
  for (size_t k = 0; k < chunk.points.size(); ++k)
    count += std::isfinite(chunk.channel_values[k * nc + depth_channel]) ? 1 : 0;
  return count;
}

std::string nde_volume_ply_header(const std::string& depth_channel, size_t count) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment nde5d NDE points below the surface (";
  out += depth_channel + ")\n";
  out += "element vertex " + std::to_string(count) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "property float value\nproperty float depth\nproperty double t\nend_header\n";
  return out;
}

void append_nde_volume(std::string& out, const NdeImage& chunk, size_t depth_channel,
                       const Normalization& n, const ValueRange& range) {
  const size_t nc = chunk.channels.size();
  for (size_t k = 0; k < chunk.points.size(); ++k) {
    const NdePoint& p = chunk.points[k];
    const double depth = chunk.channel_values[k * nc + depth_channel];
    if (!std::isfinite(depth)) continue;
    const Eigen::Vector3d below = p.position + depth * p.beam.normalized();
    for (int a = 0; a < 3; ++a) put(out, static_cast<float>(below[a]));
    for (std::uint8_t c : colour(n, range, p.value)) put(out, c);
    put(out, static_cast<float>(p.value));
    put(out, static_cast<float>(depth));
    put(out, p.t_s);
  }
}

std::string nde_volume_ply(const NdeImage& image, size_t depth_channel, const Normalization& n,
                           const ValueRange& range) {
  std::string out =
      nde_volume_ply_header(image.channels[depth_channel], nde_volume_count(image, depth_channel));
  append_nde_volume(out, image, depth_channel, n, range);
  return out;
}

std::string nde_mesh_ply(const Mesh& mesh, const std::vector<double>& vertex_values,
                         const Normalization& n, const ValueRange& range) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment nde5d NDE values on the mesh\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float value\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int a = 0; a < 3; ++a) put(out, static_cast<float>(mesh.vertices[i][a]));
    for (std::uint8_t c : colour(n, range, vertex_values[i])) put(out, c);
    put(out, static_cast<float>(vertex_values[i]));
  }
  for (const Eigen::Vector3i& f : mesh.triangles) {
    put(out, std::uint8_t{3});
    for (int a = 0; a < 3; ++a) put(out, static_cast<std::int32_t>(f[a]));
  }
  return out;
}

std::string cscan_npy(const CScan& c) {
  return npy_bytes(c.cells, static_cast<size_t>(c.rows), static_cast<size_t>(c.cols));
}

}  // namespace nde5d::nde
