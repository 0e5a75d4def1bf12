// nde5d's exceptions as Python's: bad input is a ValueError (an option, a
// value) or an OSError (a file), each naming what is wrong, so a script
// catches what it would catch from the standard library.

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "nde5d/core/error.hpp"

namespace py = pybind11;

namespace nde5d::python {

namespace {

// New exception classes, created once with the module.
PyObject* input_error = nullptr;   // nde5d.InputError(ValueError)
PyObject* option_error = nullptr;  // nde5d.OptionError(InputError)
PyObject* file_error = nullptr;    // nde5d.FileError(InputError, OSError)

PyObject* new_class(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("nde5d.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));
  return cls;
}

// Raises `cls(message)` with the attributes set (the GIL is held here).
void raise(PyObject* cls, const char* message,
           std::initializer_list<std::pair<const char*, std::string>> attributes) {
  py::object error = py::reinterpret_borrow<py::object>(cls)(message);
  for (const auto& [name, value] : attributes) error.attr(name) = value;
  PyErr_SetObject(cls, error.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  input_error = new_class(m, "InputError", PyExc_ValueError,
                          "Bad input: a file, an option or a value (the CLI's exit code 2).");
  option_error = new_class(m, "OptionError", input_error,
                           "An option out of range or of the wrong type; `field` is its dotted "
                           "name as the job file writes it (plan.standoff).");
  const py::tuple file_bases = py::make_tuple(py::handle(input_error), py::handle(PyExc_OSError));
  file_error = new_class(m, "FileError", file_bases.ptr(),
                         "A file that cannot be read, is malformed, or cannot be written; "
                         "`filename` names it.");
  // pybind11 takes a function pointer of this exact signature.
  py::register_exception_translator(
      [](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
        try {
          if (p) std::rethrow_exception(p);
        } catch (const OptionError& e) {
          raise(option_error, e.what(), {{"field", e.field()}});
        } catch (const FileError& e) {
          raise(file_error, e.what(), {{"filename", e.path()}});
        } catch (const InputError& e) {
          raise(input_error, e.what(), {});
        }
      });
}

void CallbackProgress::update(std::string_view step, size_t done, size_t total) {
  const py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (!callback_.is_none()) callback_(std::string(step), done, total);
}

}  // namespace nde5d::python
