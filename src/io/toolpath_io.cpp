#include "nde5d/io/toolpath_io.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/io/csv_rows.hpp"
#include "nde5d/io/npy.hpp"

namespace nde5d::io {

namespace {

constexpr const char* kCsvHeader = "index,kind,segment,row,col,x,y,z,qw,qx,qy,qz,nx,ny,nz,u,v,face";
constexpr size_t kCsvFields = 18;

void append_number(std::string& out, double v) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), end);
}

void append_number(std::string& out, long v) { out += std::to_string(v); }

// toolpath.npy's record: the CSV's columns without `index`, packed.
constexpr const char* kNpyDescr =
    "[('x', '<f8'), ('y', '<f8'), ('z', '<f8'), ('qw', '<f8'), ('qx', '<f8'), ('qy', '<f8'), "
    "('qz', '<f8'), ('nx', '<f8'), ('ny', '<f8'), ('nz', '<f8'), ('u', '<f8'), ('v', '<f8'), "
    "('kind', '|u1'), ('segment', '<i4'), ('row', '<i4'), ('col', '<i4'), ('face', '<i4')]";
constexpr size_t kNpyDoubles = 12;
constexpr size_t kNpyRecord = kNpyDoubles * 8 + 1 + size_t{4} * 4;
constexpr std::array<WaypointKind, 5> kKindCodes = {WaypointKind::surface, WaypointKind::approach,
                                                    WaypointKind::retract, WaypointKind::transit,
                                                    WaypointKind::home};

std::string without_spaces(std::string_view s) {
  std::string out;
  for (const char c : s)
    if (c != ' ') out += c;
  return out;
}

}  // namespace

std::string toolpath_to_csv(const Toolpath& path) {
  std::string out = kCsvHeader;
  out += '\n';
  out.reserve(path.waypoints.size() * 200);
  long index = 0;
  for (const Waypoint& w : path.waypoints) {
    const Eigen::Quaterniond q(w.T_world_tool.linear());
    const Eigen::Vector3d p = w.position();
    append_number(out, index++);
    out += ',';
    out += to_string(w.kind);
    for (long v : {long(w.segment), long(w.row), long(w.col)}) {
      out += ',';
      append_number(out, v);
    }
    for (double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), w.normal.x(), w.normal.y(),
                     w.normal.z(), w.u, w.v}) {
      out += ',';
      append_number(out, v);
    }
    out += ',';
    append_number(out, long(w.face));
    out += '\n';
  }
  return out;
}

Toolpath toolpath_from_csv(const std::string& text, const std::string& source) {
  Toolpath path;
  for_each_csv_row(text, source, kCsvHeader, [&](const std::string& where, const auto& f) {
    if (f.size() != kCsvFields)
      throw InputError(where + ": expected " + std::to_string(kCsvFields) + " fields, found " +
                       std::to_string(f.size()));
    try {
      Waypoint w;
      w.kind = waypoint_kind_from_string(f[1]);
      w.segment = csv_number<int>(f[2], where, "segment");
      w.row = csv_number<int>(f[3], where, "row");
      w.col = csv_number<int>(f[4], where, "col");
      const Eigen::Vector3d p(csv_number<double>(f[5], where, "x"),
                              csv_number<double>(f[6], where, "y"),
                              csv_number<double>(f[7], where, "z"));
      const Eigen::Quaterniond q(
          csv_number<double>(f[8], where, "qw"), csv_number<double>(f[9], where, "qx"),
          csv_number<double>(f[10], where, "qy"), csv_number<double>(f[11], where, "qz"));
      for (int k = 0; k < 3; ++k)
        if (std::abs(p[k]) > kMaxCoordinate_m)
          throw InputError(where + ": field '" + "xyz"[k] + "' is " + std::string(f[5 + k]) +
                           " m, beyond the 1000 m any cell lies within");
      if (std::abs(q.norm() - 1.0) > 1e-6)
        throw InputError(where + ": quaternion is not unit length");
      w.T_world_tool.linear() = q.normalized().toRotationMatrix();
      w.T_world_tool.translation() = p;
      w.normal = {csv_number<double>(f[12], where, "nx"), csv_number<double>(f[13], where, "ny"),
                  csv_number<double>(f[14], where, "nz")};
      w.u = csv_number<double>(f[15], where, "u");
      w.v = csv_number<double>(f[16], where, "v");
      w.face = csv_number<int>(f[17], where, "face");
      path.waypoints.push_back(w);
    } catch (const InputError& e) {
      const std::string what = e.what();
      throw InputError(what.rfind(where, 0) == 0 ? what : where + ": " + what);
    }
  });
  return path;
}

std::string toolpath_to_json(const Toolpath& path) {
  // Written by hand, not through nlohmann::json: a million waypoints would
  // otherwise build a million-node tree only to print it.
  std::string out =
      "{\"format\": \"nde5d.toolpath\", \"version\": 1, \"units\": {\"length\": \"m\"}, "
      "\"frame\": \"world\",\n\"waypoints\": [";
  out.reserve(out.size() + path.waypoints.size() * 260);
  const auto list = [&out](std::initializer_list<double> values) {
    out += '[';
    bool first = true;
    for (double v : values) {
      if (!first) out += ", ";
      first = false;
      append_number(out, v);
    }
    out += ']';
  };
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const Waypoint& w = path.waypoints[i];
    const Eigen::Quaterniond q(w.T_world_tool.linear());
    const Eigen::Vector3d p = w.position();
    out += i == 0 ? "\n{\"kind\": \"" : ",\n{\"kind\": \"";
    out += to_string(w.kind);
    out += "\", \"segment\": ";
    append_number(out, long(w.segment));
    out += ", \"row\": ";
    append_number(out, long(w.row));
    out += ", \"col\": ";
    append_number(out, long(w.col));
    out += ", \"position\": ";
    list({p.x(), p.y(), p.z()});
    out += ", \"quaternion\": ";
    list({q.w(), q.x(), q.y(), q.z()});
    out += ", \"normal\": ";
    list({w.normal.x(), w.normal.y(), w.normal.z()});
    out += ", \"u\": ";
    append_number(out, w.u);
    out += ", \"v\": ";
    append_number(out, w.v);
    out += ", \"face\": ";
    append_number(out, long(w.face));
    out += '}';
  }
  out += "\n]}\n";
  return out;
}

std::string toolpath_to_npy(const Toolpath& path) {
  const size_t n = path.waypoints.size();
  std::string shape = "(";  // appended, not `"(" + ...`: GCC 12 warns there (-Wrestrict)
  shape += std::to_string(n);
  shape += ",)";
  std::string out = npy_header_bytes(kNpyDescr, shape);
  const size_t start = out.size();
  out.resize(start + n * kNpyRecord);
  for (size_t i = 0; i < n; ++i) {
    const Waypoint& w = path.waypoints[i];
    const Eigen::Quaterniond q(w.T_world_tool.linear());
    const Eigen::Vector3d p = w.position();
    const std::array<double, kNpyDoubles> d = {p.x(),        p.y(),        p.z(), q.w(),
                                               q.x(),        q.y(),        q.z(), w.normal.x(),
                                               w.normal.y(), w.normal.z(), w.u,   w.v};
    const auto kind = static_cast<unsigned char>(w.kind);
    const std::array<std::int32_t, 4> ints = {w.segment, w.row, w.col, w.face};
    char* r = out.data() + start + i * kNpyRecord;
    std::memcpy(r, d.data(), sizeof(d));
    r[sizeof(d)] = static_cast<char>(kind);
    std::memcpy(r + sizeof(d) + 1, ints.data(), sizeof(ints));
  }
  return out;
}

Toolpath toolpath_from_npy(std::string_view bytes, const std::string& source) {
  const NpyHeader h = parse_npy_header(bytes, source);
  if (h.descr != without_spaces(kNpyDescr))
    throw FileError(source, "is not a toolpath: its dtype is " + h.descr +
                                " (expected the fields of docs/formats.md, toolpath.npy)");
  if (h.shape.size() != 1) throw FileError(source, "a toolpath has shape (waypoints,)");
  const size_t n = h.shape[0];
  if (n > (bytes.size() - h.data_offset) / kNpyRecord + 1 ||
      bytes.size() - h.data_offset != n * kNpyRecord)
    throw FileError(source, "the header says " + std::to_string(n) + " waypoints (" +
                                std::to_string(h.data_offset + n * kNpyRecord) +
                                " bytes with the header), the file has " +
                                std::to_string(bytes.size()) + " bytes");
  Toolpath path;
  path.waypoints.resize(n);
  static constexpr std::array<const char*, kNpyDoubles> kField = {
      "x", "y", "z", "qw", "qx", "qy", "qz", "nx", "ny", "nz", "u", "v"};
  for (size_t i = 0; i < n; ++i) {
    const char* r = bytes.data() + h.data_offset + i * kNpyRecord;
    std::array<double, kNpyDoubles> d{};
    std::array<std::int32_t, 4> ints{};
    std::memcpy(d.data(), r, sizeof(d));
    std::memcpy(ints.data(), r + sizeof(d) + 1, sizeof(ints));
    const auto kind = static_cast<unsigned char>(r[sizeof(d)]);
    const auto where = [&] { return source + ": waypoint " + std::to_string(i); };
    for (size_t k = 0; k < kNpyDoubles; ++k)
      if (!std::isfinite(d[k]))
        throw FileError(where(), std::string("field '") + kField[k] + "' is not finite");
    for (size_t k = 0; k < 3; ++k)
      if (std::abs(d[k]) > kMaxCoordinate_m)
        throw FileError(where(), std::string("field '") + kField[k] + "' is " +
                                     std::to_string(d[k]) +
                                     " m, beyond the 1000 m any cell lies within");
    if (kind >= kKindCodes.size())
      throw FileError(where(), "kind " + std::to_string(kind) + " is not 0 to 4");
    const Eigen::Quaterniond q(d[3], d[4], d[5], d[6]);
    if (!(std::abs(q.norm() - 1.0) <= 1e-6))
      throw FileError(where(), "quaternion is not unit length");
    Waypoint& w = path.waypoints[i];
    w.T_world_tool.linear() = q.normalized().toRotationMatrix();
    w.T_world_tool.translation() = Eigen::Vector3d(d[0], d[1], d[2]);
    w.normal = Eigen::Vector3d(d[7], d[8], d[9]);
    w.u = d[10];
    w.v = d[11];
    w.kind = kKindCodes[kind];
    w.segment = ints[0];
    w.row = ints[1];
    w.col = ints[2];
    w.face = ints[3];
  }
  return path;
}

Toolpath read_toolpath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".npy") return toolpath_from_npy(read_text_file(path), path.string());
  if (ext == ".csv") return toolpath_from_csv(read_text_file(path), path.string());
  throw FileError(path.string(), "a toolpath is a .npy or a .csv file (docs/formats.md)");
}

std::string read_text_file(const std::filesystem::path& path) {
  // One read into a buffer of the file's size: a stream buffer copied
  // through an ostringstream read at a fifth of the disk's speed.
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw FileError(path.string(), "cannot open for reading");
  const std::streamoff size = in.tellg();
  std::string text;
  if (size > 0) {
    text.resize(static_cast<size_t>(size));
    in.seekg(0);
    in.read(text.data(), size);
    if (in.gcount() != size) throw FileError(path.string(), "read failed");
  } else {
    std::ostringstream s;  // not a regular file: read to its end
    s << in.rdbuf();
    text = s.str();
  }
  if (in.bad()) throw FileError(path.string(), "read failed");
  return text;
}

}  // namespace nde5d::io
