// The Python module pzt (python/pzt/__init__.py imports it as pzt._pzt): registration of the
// areas, the conversions they share, and pzt's errors as Python exceptions.

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "pzt/core/errors.hpp"

namespace pzt::python {

py::array_t<double> ToArray(std::vector<double>&& values) {
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>(owned->size(), owned->data(), free_when_done);
}

py::array_t<double> ViewArray(const std::vector<double>& values, py::handle owner) {
  py::array_t<double> view(values.size(), values.data(), owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

std::vector<double> ToVector(py::handle values, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1) throw InvalidArgument(what + ": expected a 1-D sequence of numbers");
  return std::vector<double>(a.data(), a.data() + a.size());
}

py::object ToPython(const nlohmann::json& j) {
  // Through Python's json module: the numbers arrive as nlohmann writes them to fit.json
  // (shortest round-trip form), so a dict equals json.load of the program's file.
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json ToJson(py::handle object) {
  const py::object text = py::module_::import("json").attr("dumps")(object);
  return nlohmann::json::parse(text.cast<std::string>());
}

std::string PathOf(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace pzt::python

PYBIND11_MODULE(_pzt, m) {
  namespace py = pybind11;
  using namespace pzt::python;
  m.doc() = "pzt's libraries: logs, identification, simulation, tuning and export (docs/python.md)";
  // pzt.InputError: a bad file (its message names the file, line and field), a ValueError as
  // are the invalid arguments (InvalidArgument, same message as the program's).
  static py::exception<pzt::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pzt::InputError& e) {
      input_error(e.what());
    } catch (const pzt::InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  RegisterLogs(m);
  RegisterIdentify(m);
  RegisterSimulate(m);
  RegisterTune(m);
  RegisterExport(m);
}
