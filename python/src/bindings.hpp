#pragma once
// The _nde5d extension's parts (docs/python.md): each file binds one kind of
// thing, and nde5d/__init__.py wraps them in the documented API.

#include <pybind11/pybind11.h>

#include <string_view>

#include "nde5d/core/progress.hpp"

namespace nde5d::python {

/// The exception classes (nde5d.InputError and its kinds) and the
/// translation of nde5d's C++ exceptions into them.
void bind_errors(pybind11::module_& m);
/// Mesh and Toolpath, their arrays, and their files.
void bind_geometry(pybind11::module_& m);
/// The stages, each taking its section's options as JSON text.
void bind_stages(pybind11::module_& m);

/// A stage's progress reported to a Python callable `(step, done, total)`
/// (or to none), with the GIL taken back for the call. Ctrl-C (or an
/// exception the callable raises) stops the stage at its next report.
class CallbackProgress final : public Progress {
 public:
  explicit CallbackProgress(pybind11::object callback) : callback_(std::move(callback)) {}
  void update(std::string_view step, size_t done, size_t total) override;

 private:
  pybind11::object callback_;
};

}  // namespace nde5d::python
