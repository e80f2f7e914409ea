#pragma once
// What the binding files of the module share: numpy arrays over C++ vectors without a copy,
// JSON as Python objects, and one registration function per area (logs, identify, simulate,
// tune, export).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pzt/core/stage.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt::python {

namespace py = pybind11;

// A 1-D float64 array owning `values` (moved, not copied).
py::array_t<double> ToArray(std::vector<double>&& values);
// A read-only 1-D view of `values`, kept alive by `owner` (the Python object holding them).
py::array_t<double> ViewArray(const std::vector<double>& values, py::handle owner);
// Any 1-D sequence of numbers as a vector (one copy; numpy float64 arrays read directly).
std::vector<double> ToVector(py::handle values, const std::string& what);

py::object ToPython(const nlohmann::json& j);
nlohmann::json ToJson(py::handle object);

// A path argument: str or os.PathLike.
std::string PathOf(py::handle path);

// A plant argument: a pzt.Fit, a path to a fit.json or stage parameters file, or a dict of
// stage parameters (identify.cpp).
StageParams PlantFrom(py::handle plant);
// The fit.json of a plant argument (a pzt.Fit, a path, a dict); *where names it for errors.
nlohmann::json FitJsonFrom(py::handle plant, std::string* where);
// A gains argument: a pzt.Gains, a path to a gains.json, or its dict (tune.cpp).
GainsFile GainsFrom(py::handle gains, std::string* path);

void RegisterLogs(py::module_& m);
void RegisterIdentify(py::module_& m);
void RegisterSimulate(py::module_& m);
void RegisterTune(py::module_& m);
void RegisterExport(py::module_& m);

}  // namespace pzt::python
