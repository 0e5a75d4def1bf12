// The stages. Each takes its job-file section's options as JSON text (the
// Python layer turns keyword arguments into it) and calls the library's
// in-memory stage (nde5d/pipeline/in_memory.hpp), the one its CLI command
// runs, with the GIL released.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "bindings.hpp"
#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/depth_io.hpp"
#include "nde5d/pipeline/in_memory.hpp"
#include "nde5d/pipeline/nde_stage.hpp"
#include "nde5d/pipeline/run_stage.hpp"
#include "nde5d/pipeline/view_stage.hpp"

namespace py = pybind11;

namespace nde5d::python {

namespace {

using MeshPtr = std::shared_ptr<Mesh>;
using ToolpathPtr = std::shared_ptr<Toolpath>;
using Obstacles = std::vector<std::pair<std::string, MeshPtr>>;
using CellPtr = std::shared_ptr<motion::Cell>;

// The part and the obstacles, copied for the cell (it owns its meshes and
// scenes), as a step of the stage's progress; with the GIL released, as a
// Mesh does not change once made.
motion::Cell make_cell(const Mesh& part, const Obstacles& obstacles, Progress& progress) {
  progress.update("cell", 0, 1);
  std::vector<motion::NamedMesh> named;
  named.reserve(obstacles.size());
  for (const auto& [name, mesh] : obstacles) named.push_back({name, *mesh});
  motion::Cell cell(part, std::move(named));
  progress.update("cell", 1, 1);
  return cell;
}

// An N x 6 array of joints in radians (NaN rows: unreachable) as a solution.
kin::PathSolution solution_from(const py::array& joints, size_t waypoints) {
  const auto q = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(joints);
  if (!q || q.ndim() != 2 || q.shape(1) != 6 || static_cast<size_t>(q.shape(0)) != waypoints)
    throw InputError("joints: expected a " + std::to_string(waypoints) +
                     " x 6 array of radians (one row per waypoint)");
  kin::PathSolution s;
  s.waypoints.resize(waypoints);
  const double* p = q.data();
  for (size_t i = 0; i < waypoints; ++i) {
    kin::WaypointJoints& w = s.waypoints[i];
    w.is_reachable = true;
    for (int j = 0; j < 6; ++j) {
      w.q[j] = p[6 * i + j];
      w.is_reachable = w.is_reachable && std::isfinite(w.q[j]);
    }
  }
  return s;
}

// plan.standoff as the job file gives it ("5 mm", "0.005").
double standoff_from(const std::string& text) {
  const double standoff = units::parse_length(text, "plan.standoff");
  if (!(standoff >= 0.0 && std::isfinite(standoff)))
    throw OptionError("plan.standoff", "must be a finite length >= 0, got '" + text + "'");
  return standoff;
}

py::array_t<double> joints_array(const kin::PathSolution& s) {
  const auto n = static_cast<py::ssize_t>(s.waypoints.size());
  py::array_t<double> out({n, py::ssize_t{6}});
  double* q = out.mutable_data();
  for (const kin::WaypointJoints& w : s.waypoints)
    for (int j = 0; j < 6; ++j) *q++ = w.is_reachable ? w.q[j] : std::nan("");
  return out;
}

// The violations as columns; the Python layer makes them a structured array.
py::dict violation_columns(const motion::Certificate& c) {
  const auto n = static_cast<py::ssize_t>(c.violations.size());
  py::array_t<long long> waypoint(n);
  py::array_t<int> segment(n), row(n);
  py::array_t<bool> is_move(n);
  py::array_t<double> distance(n), where({n, py::ssize_t{3}});
  py::list kind, against, link;
  for (py::ssize_t i = 0; i < n; ++i) {
    const motion::Violation& v = c.violations[static_cast<size_t>(i)];
    waypoint.mutable_at(i) = static_cast<long long>(v.waypoint);
    segment.mutable_at(i) = v.segment;
    row.mutable_at(i) = v.row;
    is_move.mutable_at(i) = v.is_move;
    distance.mutable_at(i) = v.distance_m;
    for (int k = 0; k < 3; ++k) where.mutable_at(i, k) = v.where[k];
    kind.append(std::string(motion::to_string(v.kind)));
    against.append(v.against);
    link.append(v.link);
  }
  py::dict out;
  out["waypoint"] = waypoint;
  out["segment"] = segment;
  out["row"] = row;
  out["kind"] = kind;
  out["is_move"] = is_move;
  out["distance_m"] = distance;
  out["where"] = where;
  out["against"] = against;
  out["link"] = link;
  return out;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

void bind_stages(py::module_& m) {
  py::class_<motion::Cell, CellPtr>(m, "_Cell")
      .def(py::init([](const MeshPtr& part, const Obstacles& obstacles, py::object progress) {
             CallbackProgress p(std::move(progress));
             const py::gil_scoped_release release;
             return std::make_shared<motion::Cell>(make_cell(*part, obstacles, p));
           }),
           py::arg("mesh"), py::arg("obstacles"), py::arg("progress").none(true))
      .def_property_readonly("bodies", [](const motion::Cell& cell) {
        std::vector<std::string> names;
        for (int b = 0; b < cell.body_count(); ++b) names.push_back(cell.name(b));
        return names;
      });

  m.def(
      "_plan",
      [](const MeshPtr& mesh, const std::string& options, py::object progress) {
        const pipeline::PlanJob job = pipeline::plan_section(options, mesh != nullptr);
        CallbackProgress p(std::move(progress));
        pipeline::PathResult r;
        {
          const py::gil_scoped_release release;  // a Mesh does not change once made
          r = pipeline::plan_path(job, mesh ? std::optional<Mesh>(*mesh) : std::nullopt, &p);
        }
        return py::make_tuple(std::make_shared<Toolpath>(std::move(r.path)), r.report,
                              job.plan.standoff_m);
      },
      py::arg("mesh").none(true), py::arg("options"), py::arg("progress").none(true));

  m.def(
      "_plan_cell",
      [](const CellPtr& cell, const std::string& options, py::object progress) {
        const pipeline::PlanJob job = pipeline::plan_section(options, true);
        CallbackProgress p(std::move(progress));
        pipeline::PathResult r;
        {
          const py::gil_scoped_release release;
          r = pipeline::plan_path(job, *cell, &p);
        }
        return py::make_tuple(std::make_shared<Toolpath>(std::move(r.path)), r.report,
                              job.plan.standoff_m);
      },
      py::arg("cell"), py::arg("options"), py::arg("progress").none(true));

  m.def(
      "_order",
      [](const ToolpathPtr& path, const std::string& options, py::object progress) {
        const order::OrderOptions o = pipeline::order_section(options);
        CallbackProgress p(std::move(progress));
        pipeline::PathResult r;
        {
          const py::gil_scoped_release release;
          r = pipeline::order_path(*path, o, &p);
        }
        return py::make_tuple(std::make_shared<Toolpath>(std::move(r.path)), r.report);
      },
      py::arg("toolpath"), py::arg("options"), py::arg("progress").none(true));

  m.def(
      "_link",
      [](const ToolpathPtr& path, const CellPtr& cell, const std::string& options,
         const std::string& standoff, py::object progress) {
        const pipeline::MotionJob motion =
            pipeline::motion_section(options, standoff_from(standoff));
        if (!motion.is_linked) return py::make_tuple(path, std::string("{}"));
        CallbackProgress p(std::move(progress));
        pipeline::PathResult r;
        {
          const py::gil_scoped_release release;
          r = pipeline::link_path(*path, *cell, motion.link, &p);
        }
        return py::make_tuple(std::make_shared<Toolpath>(std::move(r.path)), r.report);
      },
      py::arg("toolpath"), py::arg("cell"), py::arg("options"), py::arg("standoff"),
      py::arg("progress").none(true));

  m.def(
      "_check",
      [](const ToolpathPtr& path, const CellPtr& cell, const std::string& options,
         const std::string& standoff, const std::optional<std::string>& robot,
         const std::optional<std::string>& post, const std::optional<py::array>& joints,
         py::object progress) {
        const pipeline::MotionJob motion =
            pipeline::motion_section(options, standoff_from(standoff));
        std::optional<pipeline::RobotJob> r;
        std::optional<post::PostOptions> p;
        std::optional<kin::PathSolution> solution;
        if (robot) r = pipeline::robot_section(*robot);
        if (post) p = pipeline::post_section(*post);
        if (joints) {
          if (!r) throw OptionError("joints", "needs a robot: section (the arm they move)");
          solution = solution_from(*joints, path->waypoints.size());
        }
        CallbackProgress report(std::move(progress));
        pipeline::CheckResult c;
        {
          const py::gil_scoped_release release;
          c = pipeline::check_motion(*path, *cell, motion.link.safety, r ? &*r : nullptr,
                                     p ? &*p : nullptr, solution ? &*solution : nullptr, &report);
        }
        return py::make_tuple(c.json, violation_columns(c.certificate));
      },
      py::arg("toolpath"), py::arg("cell"), py::arg("options"), py::arg("standoff"),
      py::arg("robot").none(true), py::arg("post").none(true), py::arg("joints").none(true),
      py::arg("progress").none(true));

  m.def(
      "_solve",
      [](const ToolpathPtr& path, const std::string& robot, py::object progress) {
        const pipeline::RobotJob r = pipeline::robot_section(robot);
        CallbackProgress p(std::move(progress));
        pipeline::SolveResult s;
        {
          const py::gil_scoped_release release;
          s = pipeline::solve_robot_path(*path, r, &p);
        }
        py::array_t<bool> reachable(static_cast<py::ssize_t>(s.solution.waypoints.size()));
        for (size_t i = 0; i < s.solution.waypoints.size(); ++i)
          reachable.mutable_at(static_cast<py::ssize_t>(i)) = s.solution.waypoints[i].is_reachable;
        return py::make_tuple(joints_array(s.solution), reachable, s.solve_json, s.joints_csv);
      },
      py::arg("toolpath"), py::arg("robot"), py::arg("progress").none(true));

  m.def(
      "_post",
      [](const ToolpathPtr& path, const std::string& robot, const std::string& post,
         const std::optional<py::array>& joints, py::object progress) {
        const pipeline::RobotJob r = pipeline::robot_section(robot);
        const post::PostOptions p = pipeline::post_section(post);
        CallbackProgress report(std::move(progress));
        std::optional<kin::PathSolution> solution;
        if (joints) solution = solution_from(*joints, path->waypoints.size());
        post::ProgramFiles files;
        {
          const py::gil_scoped_release release;
          files = pipeline::post_program(*path, r, p, solution ? &*solution : nullptr, &report);
        }
        py::dict out;
        for (const auto& [name, text] : files) out[py::str(name)] = py::bytes(text);
        return out;
      },
      py::arg("toolpath"), py::arg("robot"), py::arg("post"), py::arg("joints").none(true),
      py::arg("progress").none(true));

  m.def(
      "_reconstruct",
      [](const std::string& options, py::object progress) {
        const pipeline::ReconstructJob job = pipeline::reconstruct_section(options);
        CallbackProgress p(std::move(progress));
        pipeline::ReconstructResult r;
        {
          const py::gil_scoped_release release;
          r = pipeline::reconstruct_capture(job, &p);
        }
        const auto points = [](const std::vector<Eigen::Vector3d>& v) {
          py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
          std::copy_n(v.empty() ? nullptr : v[0].data(), 3 * v.size(), out.mutable_data());
          return out;
        };
        return py::make_tuple(std::make_shared<Mesh>(std::move(r.mesh)), points(r.cloud.points),
                              points(r.cloud.normals), points(r.cloud.colors), r.report);
      },
      py::arg("options"), py::arg("progress").none(true));

  // A depth frame of a capture folder the Python layer writes for
  // reconstruct(depth=...): raw 16-bit units, `depth_scale` a metre.
  m.def(
      "_write_depth_png",
      [](const py::array& raw, double depth_scale, const std::string& path) {
        const auto d = py::array_t<std::uint16_t, py::array::c_style>::ensure(raw);
        if (!d || d.ndim() != 2 || raw.dtype().kind() != 'u' || raw.itemsize() != 2)
          throw InputError("depth: expected H x W arrays of uint16 raw depth, got dtype " +
                           py::str(raw.dtype()).cast<std::string>());
        DepthImage image;
        image.height = static_cast<int>(d.shape(0));
        image.width = static_cast<int>(d.shape(1));
        image.depth_scale = depth_scale;
        image.data.assign(d.data(), d.data() + d.size());
        io::write_depth_png(image, path);
      },
      py::arg("raw"), py::arg("depth_scale"), py::arg("path"));

  // A colour frame registered to a depth frame: H x W x 3 uint8 RGB.
  m.def(
      "_write_color_png",
      [](const py::array& rgb, const std::string& path) {
        const auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(rgb);
        if (!c || c.ndim() != 3 || c.shape(2) != 3 || rgb.dtype().kind() != 'u' ||
            rgb.itemsize() != 1)
          throw InputError("colors: expected H x W x 3 arrays of uint8 RGB, got dtype " +
                           py::str(rgb.dtype()).cast<std::string>() + " and " +
                           std::to_string(rgb.ndim()) + " dimensions");
        ColorImage image;
        image.height = static_cast<int>(c.shape(0));
        image.width = static_cast<int>(c.shape(1));
        image.rgb.assign(c.data(), c.data() + c.size());
        io::write_color_png(image, path);
      },
      py::arg("rgb"), py::arg("path"));

  m.def(
      "_read_depth",
      [](const std::string& path, double depth_scale) {
        DepthImage image;
        {
          const py::gil_scoped_release release;
          image = io::read_depth_frame(path, depth_scale);
        }
        py::array_t<std::uint16_t> out({py::ssize_t{image.height}, py::ssize_t{image.width}});
        std::copy(image.data.begin(), image.data.end(), out.mutable_data());
        return out;
      },
      py::arg("path"), py::arg("depth_scale"));

  // The file-based stages: a job (a file, or sections as JSON text) into a
  // folder, as `nde5d run`, `nde5d fuse` and `nde5d simulate` write it;
  // each returns report.json's text.
  m.def(
      "_run",
      [](const std::optional<std::string>& job_file, const std::string& sections,
         const std::string& out, const std::optional<std::string>& from, py::object progress) {
        pipeline::RunControl control;
        if (from) {
          control.from = enum_from_name<pipeline::RunStage>(*from);
          if (!control.from)
            throw OptionError(
                "from_stage",
                "expected one of " + enum_choices<pipeline::RunStage>() + ", got '" + *from + "'");
        }
        std::optional<std::filesystem::path> file;
        if (job_file) file = *job_file;
        const pipeline::Job job =
            pipeline::load_job(file, pipeline::job_text_overrides(sections, "job"));
        CallbackProgress p(std::move(progress));
        {
          const py::gil_scoped_release release;
          pipeline::run_job(job, out, &p, control);
        }
        return read_file(std::filesystem::path(out) / "report.json");
      },
      py::arg("job_file").none(true), py::arg("sections"), py::arg("out"),
      py::arg("from_stage").none(true), py::arg("progress").none(true));
  m.def(
      "_view",
      [](const std::string& dir, size_t triangles, size_t points) {
        if (triangles == 0 || points == 0)
          throw OptionError(triangles == 0 ? "max_triangles" : "max_points", "must be > 0");
        pipeline::ViewSummary s;
        {
          const py::gil_scoped_release release;
          s = pipeline::run_view(dir, {triangles, points});
        }
        return py::make_tuple(s.layers, s.warnings);
      },
      py::arg("dir"), py::arg("max_triangles"), py::arg("max_points"));
  m.def("_options", [] {
    py::dict out;
    for (const auto& [section, rows] : pipeline::job_options()) {
      py::list list;
      for (const schema::Doc& d : rows) {
        py::dict row;
        row["key"] = d.key;
        row["kind"] = d.kind;
        row["default"] = d.default_text;
        row["range"] = d.range;
        row["help"] = d.help;
        list.append(row);
      }
      out[py::str(section)] = list;
    }
    return out;
  });
  m.def(
      "_fuse",
      [](const std::string& sections, const std::string& out, py::object progress) {
        const pipeline::FuseJob job =
            pipeline::load_fuse_job(std::nullopt, pipeline::job_text_overrides(sections, "job"));
        CallbackProgress p(std::move(progress));
        {
          const py::gil_scoped_release release;
          pipeline::run_fuse(job, out, &p);
        }
        return read_file(std::filesystem::path(out) / "report.json");
      },
      py::arg("sections"), py::arg("out"), py::arg("progress").none(true));
  m.def(
      "_simulate",
      [](const std::string& sections, const std::string& out, py::object progress) {
        const pipeline::SimulateJob job = pipeline::load_simulate_job(
            std::nullopt, pipeline::job_text_overrides(sections, "job"));
        CallbackProgress p(std::move(progress));
        {
          const py::gil_scoped_release release;
          pipeline::run_simulate(job, out, &p);
        }
        return read_file(std::filesystem::path(out) / "report.json");
      },
      py::arg("sections"), py::arg("out"), py::arg("progress").none(true));
}

}  // namespace nde5d::python
