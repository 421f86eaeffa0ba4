// `stabilis._stabilis`: the compiled half of the Python package (python/stabilis/__init__.py is the
// other). Errors cross as Python exceptions:
//   stabilis::InputError        → stabilis.InputError (a ValueError) with .file, .line, .col,
//                                 .message; str() is the CLI's "FILE:LINE:COL: error: MESSAGE"
//   design::UncontrollableModeError → stabilis.UncontrollableModeError (a ValueError) with .modes
//   stabilis::PreconditionError → ValueError
// Numerical trouble and negative verdicts are values (statuses, verdicts), never exceptions.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "stabilis/design/pole_placement.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::python {
namespace {

// A Python exception class deriving from `base`, created once per interpreter.
py::object MakeExceptionClass(py::module_& m, const char* name, PyObject* base, const char* doc) {
  py::object type = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc((std::string("stabilis.") + name).c_str(), doc, base, nullptr));
  if (!type) throw py::error_already_set();
  m.attr(name) = type;
  return type;
}

void Raise(const py::object& type, const py::object& instance) { PyErr_SetObject(type.ptr(), instance.ptr()); }

}  // namespace
}  // namespace stabilis::python

PYBIND11_MODULE(_stabilis, m) {
  namespace py = pybind11;
  using namespace stabilis::python;
  m.doc() = "Stabilis: design and certification of state-feedback controllers for nonlinear plants (compiled core)";
  m.attr("__version__") = STABILIS_PYTHON_VERSION;

  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static const py::object& input_error = *new py::object(MakeExceptionClass(
      m, "InputError", PyExc_ValueError,
      "Bad user input (a spec, a matrix file, a design document). Attributes: file, line, col (1-based, 0 when "
      "unknown) and message (without the position); str() is the CLI's 'FILE:LINE:COL: error: MESSAGE'."));
  static const py::object& uncontrollable = *new py::object(MakeExceptionClass(
      m, "UncontrollableModeError", PyExc_ValueError,
      "place(): (A, B) has an uncontrollable mode that is not among the requested poles; .modes lists them."));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const stabilis::InputError& e) {
      py::object instance = input_error(py::str(e.what()));
      instance.attr("file") = e.where().file;
      instance.attr("line") = e.where().line;
      instance.attr("col") = e.where().column;
      instance.attr("message") = e.message();
      Raise(input_error, instance);
    } catch (const stabilis::design::UncontrollableModeError& e) {
      py::object instance = uncontrollable(py::str(e.what()));
      instance.attr("modes") = ToNumpy(e.modes());
      Raise(uncontrollable, instance);
    } catch (const stabilis::PreconditionError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  BindMatrix(m);
  BindProblem(m);
  BindDesign(m);
  BindSimulate(m);
  BindHomotopy(m);
}
