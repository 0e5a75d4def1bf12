#include "nde5d/io/toolpath_io.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/io/csv_rows.hpp"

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
