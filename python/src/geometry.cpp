// Mesh and Toolpath, neither changed once made. A Mesh's arrays are
// read-only views of its memory (no copy); a Toolpath's are views where a waypoint holds the value
// (its position, normal, row, ...) and computed for the quaternions. A toolpath built from arrays
// goes through the toolpath.npy reader, so it is checked exactly as a file is.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <memory>

#include "bindings.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"

namespace py = pybind11;

namespace nde5d::python {

namespace {

// A read-only array over `data`, kept alive by `owner` (the Python object).
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
               const py::handle owner) {
  py::array out(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
  out.attr("flags").attr("writeable") = false;
  return out;
}

std::string shape_text(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out += (i ? ", " : "") + std::to_string(a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

// An N x 3 array of `kinds` (numpy dtype kinds: 'f' float, 'i' int, 'u' unsigned).
void check_n_by_3(const py::array& a, const char* name, const char* kinds) {
  if (std::string(kinds).find(a.dtype().kind()) == std::string::npos)
    throw InputError(std::string(name) + ": expected " +
                     (std::string(kinds) == "iu" ? "integer indices" : "numbers") + ", got dtype " +
                     py::str(a.dtype()).cast<std::string>());
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(std::string(name) + ": expected an N x 3 array, got shape " + shape_text(a));
}

std::vector<Eigen::Vector3d> vertices_from(const py::array& a) {
  check_n_by_3(a, "vertices", "fiu");
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(v.shape(0)));
  const double* p = v.data();
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (!out[i].allFinite()) throw InputError("vertices[" + std::to_string(i) + "] is not finite");
  }
  return out;
}

std::vector<Eigen::Vector3i> triangles_from(const py::array& a, size_t vertices) {
  check_n_by_3(a, "triangles", "iu");
  const auto t = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Eigen::Vector3i> out(static_cast<size_t>(t.shape(0)));
  const long long* p = t.data();
  for (size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const long long index = p[3 * i + k];
      if (index < 0 || static_cast<size_t>(index) >= vertices)
        throw InputError("triangles[" + std::to_string(i) + "] indexes vertex " +
                         std::to_string(index) + ", and the mesh has " + std::to_string(vertices));
      out[i][k] = static_cast<int>(index);
    }
  return out;
}

py::array vectors_view(const std::vector<Eigen::Vector3d>& v, const py::handle owner) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return view(v.empty() ? nullptr : v[0].data(), {n, 3}, {sizeof(Eigen::Vector3d), sizeof(double)},
              owner);
}

// One member of every waypoint as an array: `columns` values of T from `member` on.
template <typename T>
py::array waypoint_view(const Toolpath& path, const T* member, py::ssize_t columns,
                        const py::handle owner) {
  const auto n = static_cast<py::ssize_t>(path.waypoints.size());
  const py::ssize_t stride = sizeof(Waypoint);
  if (columns == 1) return view(member, {n}, {stride}, owner);
  return view(member, {n, columns}, {stride, sizeof(T)}, owner);
}

}  // namespace

void bind_geometry(py::module_& m) {
  py::class_<Mesh, std::shared_ptr<Mesh>>(m, "Mesh", py::dynamic_attr(),
                                          R"(A triangle mesh in metres.

`vertices` (N x 3 float64) and `triangles` (M x 3 int32, counter-clockwise
seen from outside) are read-only views of the mesh's memory. A mesh does not
change once made (so a view never outlives its memory): make a new one.)")
      .def(py::init([](const py::array& vertices, const py::array& triangles) {
             auto mesh = std::make_shared<Mesh>();
             mesh->vertices = vertices_from(vertices);
             mesh->triangles = triangles_from(triangles, mesh->vertices.size());
             return mesh;
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_property_readonly("vertices",
                             [](const py::object& self) {
                               return vectors_view(self.cast<const Mesh&>().vertices, self);
                             })
      .def_property_readonly("triangles",
                             [](const py::object& self) {
                               const Mesh& mesh = self.cast<const Mesh&>();
                               const auto n = static_cast<py::ssize_t>(mesh.triangles.size());
                               return view(
                                   mesh.triangles.empty() ? nullptr : mesh.triangles[0].data(),
                                   {n, 3}, {sizeof(Eigen::Vector3i), sizeof(int)}, self);
                             })
      .def_property_readonly(
          "vertex_normals",
          [](const py::object& self) {
            return vectors_view(self.cast<const Mesh&>().vertex_normals, self);
          },
          "Unit vertex normals (N x 3), or an empty 0 x 3 array.")
      .def("__repr__", [](const Mesh& mesh) {
        return "nde5d.Mesh(" + std::to_string(mesh.vertices.size()) + " vertices, " +
               std::to_string(mesh.triangles.size()) + " triangles)";
      });

  m.def(
      "_read_mesh",
      [](const std::string& path, const std::string& units) {
        const double scale = units::length_scale(units, "units");
        const py::gil_scoped_release release;
        return std::make_shared<Mesh>(io::read_mesh(path, {scale}));
      },
      py::arg("path"), py::arg("units"));
  m.def(
      "_write_mesh",
      [](const Mesh& mesh, const std::string& path) {
        const py::gil_scoped_release release;
        io::write_mesh_ply(mesh, path);
      },
      py::arg("mesh"), py::arg("path"));

  py::class_<Toolpath, std::shared_ptr<Toolpath>>(m, "_Toolpath", py::dynamic_attr())
      .def_static(
          "from_npy",
          [](const py::bytes& bytes, const std::string& source) {
            const std::string_view data = bytes;
            const py::gil_scoped_release release;
            return std::make_shared<Toolpath>(io::toolpath_from_npy(data, source));
          },
          py::arg("data"), py::arg("source"))
      .def_static(
          "read",
          [](const std::string& path) {
            const py::gil_scoped_release release;
            return std::make_shared<Toolpath>(io::read_toolpath(path));
          },
          py::arg("path"))
      .def(
          "encode",
          [](const Toolpath& path, const std::string& format) {
            std::string out;
            {
              const py::gil_scoped_release release;
              if (format == "npy")
                out = io::toolpath_to_npy(path);
              else if (format == "csv")
                out = io::toolpath_to_csv(path);
              else if (format == "json")
                out = io::toolpath_to_json(path);
              else
                throw InputError("format: expected npy, csv or json, got '" + format + "'");
            }
            return py::bytes(out);
          },
          py::arg("format"))
      .def("__len__", [](const Toolpath& path) { return path.waypoints.size(); })
      .def_property_readonly(
          "positions",
          [](const py::object& self) {
            const auto& path = self.cast<const Toolpath&>();
            return path.waypoints.empty()
                       ? view<double>(nullptr, {0, 3}, {24, 8}, self)
                       : waypoint_view(path, path.waypoints[0].T_world_tool.translation().data(), 3,
                                       self);
          })
      .def_property_readonly("quaternions",
                             [](const Toolpath& path) {
                               const auto n = static_cast<py::ssize_t>(path.waypoints.size());
                               py::array_t<double> out({n, py::ssize_t{4}});
                               double* q = out.mutable_data();
                               {
                                 const py::gil_scoped_release release;
                                 for (const Waypoint& w : path.waypoints) {
                                   const Eigen::Quaterniond r(w.T_world_tool.linear());
                                   *q++ = r.w();
                                   *q++ = r.x();
                                   *q++ = r.y();
                                   *q++ = r.z();
                                 }
                               }
                               return out;
                             })
      .def_property_readonly("normals",
                             [](const py::object& self) {
                               const auto& path = self.cast<const Toolpath&>();
                               return path.waypoints.empty()
                                          ? view<double>(nullptr, {0, 3}, {24, 8}, self)
                                          : waypoint_view(path, path.waypoints[0].normal.data(), 3,
                                                          self);
                             })
      .def_property_readonly("_members", [](const py::object& self) {
        // The int and float members, each a 1-D view: kinds, segments, rows, cols, faces, u, v.
        const auto& path = self.cast<const Toolpath&>();
        py::dict out;
        static_assert(sizeof(WaypointKind) == sizeof(int));
        if (path.waypoints.empty()) return out;
        const Waypoint& w = path.waypoints[0];
        out["kinds"] = waypoint_view(path, reinterpret_cast<const int*>(&w.kind), 1, self);
        out["segments"] = waypoint_view(path, &w.segment, 1, self);
        out["rows"] = waypoint_view(path, &w.row, 1, self);
        out["cols"] = waypoint_view(path, &w.col, 1, self);
        out["faces"] = waypoint_view(path, &w.face, 1, self);
        out["u"] = waypoint_view(path, &w.u, 1, self);
        out["v"] = waypoint_view(path, &w.v, 1, self);
        return out;
      });
}

}  // namespace nde5d::python
