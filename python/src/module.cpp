// The compiled part of the nde5d Python package; nde5d/__init__.py is the
// documented API over it (docs/python.md).

#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_nde5d, m) {
  m.doc() = "nde5d's stages in C++ (use the nde5d package, not this module)";
  m.attr("__version__") = NDE5D_VERSION;
  nde5d::python::bind_errors(m);
  nde5d::python::bind_geometry(m);
  nde5d::python::bind_stages(m);
}
