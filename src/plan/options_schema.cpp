#include "nde5d/plan/options_schema.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace nde5d::plan {

namespace {

using schema::Range;
using schema::Schema;

// The frame's origin and rotation are fields of their own because they are
// Eigen blocks of the frame, not members.
Schema<Approach>::Field frame_field() {
  Schema<Approach>::Field f;
  f.key = "origin";
  f.kind = "[x, y, z] lengths (m)";
  f.help = "Centre of the approach rectangle, on the probe's side of the part";
  f.decode = [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
    a.T_world_approach.translation() = schema::parse_point(v, field);
  };
  f.encode = [](const Approach& a) -> std::optional<Value> {
    return schema::encode_vector(a.T_world_approach.translation());
  };
  f.is_required = true;
  return f;
}

// origin + look_at (+ up) → the frame; refuses both or neither of look_at and rotation.
void look_at(const Value& v, Approach& a, const std::string& field) {
  if (v.has("look_at") == v.has("rotation"))
    throw OptionError(field, "give exactly one of look_at and rotation");
  if (!v.has("look_at")) {
    if (v.has("up")) throw OptionError(field + ".up", "only goes with look_at");
    return;
  }
  const Eigen::Vector3d origin = a.T_world_approach.translation();
  const Eigen::Vector3d target = schema::parse_point(*v.find("look_at"), field + ".look_at");
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (const Value* u = v.find("up")) {
    up = schema::parse_direction(*u, field + ".up");
  } else if ((target - origin).norm() > 0 && std::abs((target - origin).normalized().z()) > 0.99) {
    up = Eigen::Vector3d::UnitY();  // looking straight down or up: world z cannot be "up"
  }
  a.T_world_approach = look_at_frame(origin, target, up, field);
}

// [a, b]: two lengths, each named by its index in errors.
std::array<double, 2> two_lengths(const Value& v, const std::string& field, const char* names) {
  if (!v.is_list() || v.size() != 2)
    throw OptionError(field, std::string("expected a list of 2 values ") + names);
  std::array<double, 2> out{};
  for (size_t i = 0; i < 2; ++i) {
    const std::string fi = field + "[" + std::to_string(i) + "]";
    out[i] = units::parse_length(schema::scalar_text(v.items()[i], fi), fi);
  }
  return out;
}

Value encode_two(double a, double b) { return Value::list({Value::number(a), Value::number(b)}); }

const Schema<RegionMesh>& region_mesh_schema() {
  static const Schema<RegionMesh> s = [] {
    Schema<RegionMesh> t;
    t.path("path", &RegionMesh::path, "Mesh lying on the region: PLY, OBJ, STL or OFF").required();
    t.text("units", &RegionMesh::units, "Units of its coordinates: m | mm | cm | in | ft");
    t.length("tolerance", &RegionMesh::tolerance_m, Range::above(0),
             "A face of the part is in the region when its centroid lies this close to the mesh");
    t.check([](const RegionMesh& m, const std::string& field) {
      (void)units::length_scale(m.units, field + ".units");
    });
    return t;
  }();
  return s;
}

}  // namespace

const Schema<Approach>& approach_schema() {
  static const Schema<Approach> s = [] {
    Schema<Approach> t;
    t.field(frame_field());
    t.read_by_after("look_at", "[x, y, z] lengths (m)",
                    "Point the rays travel toward (or give rotation)");
    t.read_by_after("up", "[x, y, z] direction",
                    "With look_at: the rectangle's y axis hint (default world z; y when looking "
                    "straight down or up)");
    t.field({"rotation",
             "rotation",
             "",
             "Rectangle frame in the world (rays along its -z), instead of look_at",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
               a.T_world_approach.linear() = schema::parse_rotation(v, field);
             },
             [](const Approach& a) -> std::optional<Value> {
               return schema::encode_rotation(a.T_world_approach.linear());
             },
             {},
             false});
    t.field({"size",
             "[width, height] lengths (m)",
             ">= 0",
             "Rectangle across rows (x) and along a row (y)",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
               const auto [w, h] = two_lengths(v, field, "[width, height]");
               a.width_m = w;
               a.height_m = h;
             },
             [](const Approach& a) -> std::optional<Value> {
               return encode_two(a.width_m, a.height_m);
             },
             {},
             true});
    t.field({"resolution",
             "[rows, points per row] integers",
             "1 .. 2147483647",
             "Grid counts, both edges included (or give step)",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
               if (!v.is_list() || v.size() != 2)
                 throw OptionError(field, "expected a list of 2 values [rows, points per row]");
               std::array<int, 2> r{};
               for (size_t i = 0; i < 2; ++i) {
                 const std::string fi = field + "[" + std::to_string(i) + "]";
                 r[i] =
                     static_cast<int>(units::parse_integer(schema::scalar_text(v.items()[i], fi),
                                                           fi, 1, std::numeric_limits<int>::max()));
               }
               a.resolution = r;
               a.step_m.reset();
             },
             [](const Approach& a) -> std::optional<Value> {
               if (!a.resolution) return std::nullopt;
               return Value::list(
                   {Value::integer((*a.resolution)[0]), Value::integer((*a.resolution)[1])});
             },
             {},
             false});
    t.field({"step",
             "[between rows, along a row] lengths (m)",
             "> 0",
             "Grid spacing (or give resolution)",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
               a.step_m = two_lengths(v, field, "[between rows, along a row]");
               a.resolution.reset();
             },
             [](const Approach& a) -> std::optional<Value> {
               if (!a.step_m) return std::nullopt;
               return encode_two((*a.step_m)[0], (*a.step_m)[1]);
             },
             {},
             false});
    t.length("max_distance", &Approach::max_distance_m, Range::above(0), "Ray length");
    t.length("edge_margin", &Approach::edge_margin_m, Range::at_least(0),
             "Rows and row ends this far inside the rectangle's edges (at most half a side)");
    t.field({"region",
             "[[x, y], ...] lengths (m)",
             ">= 3 corners",
             "A polygon on the rectangle (its x, y): only surface points inside it are scanned "
             "and measured",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context&) {
               if (!v.is_list()) throw OptionError(field, "expected a list of [x, y] corners");
               a.region.clear();
               for (size_t i = 0; i < v.size(); ++i) {
                 const auto [x, y] =
                     two_lengths(v.items()[i], field + "[" + std::to_string(i) + "]", "[x, y]");
                 a.region.emplace_back(x, y);
               }
             },
             [](const Approach& a) -> std::optional<Value> {
               if (a.region.empty()) return std::nullopt;
               std::vector<Value> corners;
               for (const Eigen::Vector2d& p : a.region)
                 corners.push_back(encode_two(p.x(), p.y()));
               return Value::list(corners);
             },
             {},
             false});
    t.field({"faces",
             "[face, ...] integers, or a path",
             ">= 0",
             "A set of the part's faces, numbered as the mesh file's triangles from 0: listed, "
             "or a text file of them (whitespace or commas, a-b ranges, # comments)",
             [](const Value& v, Approach& a, const std::string& field, const schema::Context& ctx) {
               a.faces.clear();
               a.faces_file.clear();
               if (!v.is_list()) {
                 std::filesystem::path p = schema::scalar_text(v, field);
                 if (p.empty()) throw OptionError(field, "is empty");
                 a.faces_file = p.is_relative() ? ctx.base_dir / p : p;
                 return;
               }
               if (v.size() == 0) throw OptionError(field, "lists no face");
               for (size_t i = 0; i < v.size(); ++i) {
                 const std::string fi = field + "[" + std::to_string(i) + "]";
                 a.faces.push_back(units::parse_integer(schema::scalar_text(v.items()[i], fi), fi,
                                                        0, std::numeric_limits<int>::max()));
               }
             },
             [](const Approach& a) -> std::optional<Value> {
               if (!a.faces_file.empty()) return Value::text(a.faces_file.string());
               if (a.faces.empty()) return std::nullopt;
               std::vector<Value> out;
               for (const long long f : a.faces) out.push_back(Value::integer(f));
               return Value::list(out);
             },
             {},
             false});
    t.section("region_mesh", &Approach::region_mesh, region_mesh_schema(),
              "A mesh lying on the region (a patch cut from the part): the part's faces near it");
    t.check([](const Approach& a, const std::string& field) {
      if ((!a.faces.empty() || !a.faces_file.empty()) && a.region_mesh)
        throw OptionError(field, "give at most one of faces and region_mesh");
    });
    t.choice("mode", &Approach::mode, "raycast: rays onto the mesh; gantry: the grid itself");
    t.after(look_at);
    return t;
  }();
  return s;
}

const Schema<CoverageOptions>& coverage_schema() {
  static const Schema<CoverageOptions> s = [] {
    Schema<CoverageOptions> t;
    t.length("footprint", &CoverageOptions::footprint_m, Range::above(0),
             "Radius of the probe's footprint on the surface (default 0.75 x the largest step)");
    t.field(
        {"ellipse",
         "[along the row, across rows] lengths (m)",
         "> 0",
         "A line array's footprint instead: semi-axes along tool x and tool y",
         [](const Value& v, CoverageOptions& o, const std::string& field, const schema::Context&) {
           o.ellipse_m = two_lengths(v, field, "[along the row, across rows]");
           for (size_t i = 0; i < 2; ++i)
             Range::above(0).check((*o.ellipse_m)[i], field + "[" + std::to_string(i) + "]");
         },
         [](const CoverageOptions& o) -> std::optional<Value> {
           if (!o.ellipse_m) return std::nullopt;
           return encode_two((*o.ellipse_m)[0], (*o.ellipse_m)[1]);
         },
         {},
         false});
    t.check([](const CoverageOptions& o, const std::string& field) {
      if (o.footprint_m && o.ellipse_m)
        throw OptionError(field, "give footprint or ellipse, not both");
    });
    t.fraction("min_coverage", &CoverageOptions::min_fraction, Range::closed(0, 1),
               "Share of the region that must be covered, else exit 3 (e.g. 99.5 %)");
    return t;
  }();
  return s;
}

const Schema<PlanOptions>& plan_options_schema() {
  static const Schema<PlanOptions> s = [] {
    Schema<PlanOptions> t;
    t.list("approaches", &PlanOptions::approaches, approach_schema(),
           "Approach rectangles, each planned as one segment")
        .required();
    t.choice("method", &PlanOptions::method,
             "ray_grid: parallel rays from each rectangle; slice: plane cuts of the mesh");
    t.choice("spacing", &PlanOptions::spacing,
             "ray_grid: steps on the approach plane, or on the surface");
    t.section("coverage", &PlanOptions::coverage, coverage_schema(),
              "Footprint and required share of the region (reported by every planner)");
    t.choice("orientation", &PlanOptions::orientation,
             "Which normal orients the tool (tool +z = -normal)");
    t.rotation("fixed_rotation", &PlanOptions::fixed_R_world_tool,
               "R_world_tool of every waypoint with orientation: fixed");
    t.length("standoff", &PlanOptions::standoff_m, Range::at_least(0),
             "Probe lift-off along the normal");
    t.angle("crease_angle", &PlanOptions::crease_angle_rad, Range::closed(0, std::numbers::pi),
            "Interpolated normals do not blend across sharper edges");
    t.choice("back_faces", &PlanOptions::back_faces, "Hits on triangles facing away from the ray");
    t.check([](const PlanOptions& o, const std::string& field) { validate(o, true, field); });
    return t;
  }();
  return s;
}

}  // namespace nde5d::plan
