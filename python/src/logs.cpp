// pzt.read_log and pzt.Log: the logs identify fits, read as `pzt identify` reads them
// (identify/stage_log.hpp), or built from arrays.

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "logs.hpp"
#include "pzt/core/errors.hpp"

namespace pzt::python {

identify::LogReadOptions ReadOptions(const py::kwargs& options) {
  identify::LogReadOptions o;
  for (const auto& [key, value] : options) {
    const std::string name = py::str(key);
    if (name == "time_col")
      o.time_column = py::str(value);
    else if (name == "input_col")
      o.input_column = py::str(value);
    else if (name == "output_col")
      o.output_column = py::str(value);
    else if (name == "rate")
      o.rate_Hz = value.cast<double>();
    else if (name == "time_unit")
      o.time_unit = value.cast<std::string>();
    else if (name == "input_unit")
      o.input_unit = value.cast<std::string>();
    else if (name == "output_unit")
      o.output_unit = value.cast<std::string>();
    else if (name == "min_samples")
      o.min_samples = value.cast<size_t>();
    else
      throw InvalidArgument("read_log: unknown option '" + name +
                            "' (time_col, input_col, output_col, rate, time_unit, input_unit, "
                            "output_unit, min_samples)");
  }
  o.Validate();
  return o;
}

identify::StageLog LogFromArrays(py::handle t_s, py::handle u, py::handle y,
                                 const std::string& name, size_t min_samples) {
  identify::StageLog log;
  log.file = name;
  log.t_s = ToVector(t_s, name + ": t_s");
  log.u_V = ToVector(u, name + ": u");
  log.y_m = ToVector(y, name + ": y");
  log.line.assign(log.t_s.size(), 0);
  identify::CheckStageLog(log, min_samples);
  return log;
}

std::vector<identify::StageLog> LogsFrom(py::handle logs, const identify::LogReadOptions& read,
                                         const std::string& what) {
  std::vector<py::handle> items;
  const bool one = py::isinstance<py::str>(logs) || py::hasattr(logs, "__fspath__") ||
                   py::isinstance<identify::StageLog>(logs) ||
                   (py::isinstance<py::tuple>(logs) && py::len(logs) == 3 &&
                    !py::isinstance<py::str>(logs[py::int_(0)]) &&
                    !py::isinstance<py::tuple>(logs[py::int_(0)]));
  if (one)
    items.push_back(logs);
  else
    for (py::handle item : logs) items.push_back(item);
  std::vector<identify::StageLog> out;
  for (size_t i = 0; i < items.size(); ++i) {
    py::handle item = items[i];
    if (py::isinstance<identify::StageLog>(item))
      out.push_back(item.cast<const identify::StageLog&>());
    else if (py::isinstance<py::tuple>(item) && py::len(item) == 3)
      out.push_back(LogFromArrays(item[py::int_(0)], item[py::int_(1)], item[py::int_(2)],
                                  what + "[" + std::to_string(i) + "]", read.min_samples));
    else if (py::isinstance<py::str>(item) || py::hasattr(item, "__fspath__"))
      out.push_back(identify::ReadStageLog(PathOf(item), read));
    else
      throw InvalidArgument(what + "[" + std::to_string(i) +
                            "]: expected a path, a pzt.Log or a (t_s, u, y) tuple of arrays");
  }
  return out;
}

void RegisterLogs(py::module_& m) {
  using identify::StageLog;
  py::class_<StageLog>(m, "Log",
                       "A log of input and measured displacement in SI units (t_s [s], u [V or "
                       "N], y [m]); the arrays are read-only views of the log.")
      .def(py::init([](py::handle t_s, py::handle u, py::handle y, const std::string& name) {
             return LogFromArrays(t_s, u, y, name, 20);
           }),
           py::arg("t_s"), py::arg("u"), py::arg("y"), py::arg("name") = "<arrays>",
           "A log from arrays (copied once), checked as a file is: equal lengths, finite "
           "values, strictly increasing time, at least 20 samples.")
      .def_readonly("file", &StageLog::file)
      .def_property_readonly(
          "t_s", [](py::object self) { return ViewArray(self.cast<StageLog&>().t_s, self); })
      .def_property_readonly(
          "u", [](py::object self) { return ViewArray(self.cast<StageLog&>().u_V, self); })
      .def_property_readonly(
          "y", [](py::object self) { return ViewArray(self.cast<StageLog&>().y_m, self); })
      .def_readonly("input_unit", &StageLog::input_unit)
      .def("__len__", &StageLog::size)
      .def("__repr__", [](const StageLog& log) {
        return "<pzt.Log " + log.file + ": " + std::to_string(log.size()) + " samples>";
      });
  m.def(
      "read_log",
      [](py::handle path, const py::kwargs& options) {
        return identify::ReadStageLog(PathOf(path), ReadOptions(options));
      },
      py::arg("path"),
      "Read a log as `pzt identify` does. Options (the program's flags): time_col, input_col,\n"
      "output_col (header name or 1-based index, as str), rate (Hz, logs without a time\n"
      "column), time_unit, input_unit, output_unit, min_samples. A bad file raises\n"
      "pzt.InputError naming the file, line and column.");
}

}  // namespace pzt::python
