// pzt.export: a controller file from tuned gains, the text `pzt export` writes (export/
// export_job.hpp: the controller the gains were tuned with, the caller's choices on top).
// Its warnings are Python warnings (UserWarning).

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/export_job.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt::python {

namespace {

std::string Export(py::handle gains_arg, const std::string& format_name, double ts_s,
                   const std::string& unit, const std::string& integral_method,
                   const std::string& derivative_method, double tf_s, const std::string& dof,
                   const std::string& ros_distro, bool error_previous_target,
                   const std::optional<std::string>& mode,
                   const std::optional<std::string>& observer_drive,
                   const std::optional<std::string>& anti_windup,
                   const std::optional<std::pair<double, double>>& u_limit, py::handle plant,
                   const std::string& scenario, double t_end_s) {
  const std::string format = FindExportFormat(format_name).name;  // an unknown name throws here
  std::string path;
  const GainsFile gains = GainsFrom(gains_arg, &path);
  ExportSettings s;
  s.sample_time_s = ts_s;
  s.integral_method = ParseDiscreteMethod(integral_method);
  s.derivative_method = ParseDiscreteMethod(derivative_method);
  if (tf_s < 0) ThrowViolation("tf", tf_s, ">= 0");
  s.derivative_filter_s = tf_s;
  s.unit = ParseLengthUnit(unit);
  s.dof = dof;
  s.ros_distro = ParseRosDistro(ros_distro);
  s.linuxcnc_error_previous_target = error_previous_target;
  if (mode) s.mode = ParseLoopMode(*mode);
  if (observer_drive) s.observer_drive = ParseObserverDrive(*observer_drive);
  if (anti_windup) s.anti_windup = ParseAntiWindup(*anti_windup);
  if (u_limit) {
    if (!(u_limit->first < u_limit->second)) throw InvalidArgument("u_limit: needs lo < hi");
    s.u_limit_V = *u_limit;
  }
  if (!plant.is_none()) s.plant = PlantFrom(plant);
  if (!scenario.empty()) s.reference = ParseSignalSpec(scenario);
  s.t_end_s = t_end_s;
  const ExportPlan plan = PlanExport(gains, path, s);
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& w : plan.warnings)
    warn(w, py::module_::import("builtins").attr("UserWarning"), 2);
  return RenderExport(format, plan.spec);
}

}  // namespace

void RegisterExport(py::module_& m) {
  m.def("export_formats", [] {
    std::vector<std::string> names;
    for (const ExportFormatInfo& f : ExportFormats()) names.push_back(f.name);
    return names;
  });
  const ExportSettings defaults;
  m.def("export", &Export, py::arg("gains"), py::kw_only(), py::arg("format"),
        py::arg("ts") = defaults.sample_time_s, py::arg("unit") = "um",
        py::arg("integral_method") = "tustin", py::arg("derivative_method") = "backward-euler",
        py::arg("tf") = 0.0, py::arg("dof") = defaults.dof,
        py::arg("ros_distro") = RosDistroName(kDefaultRosDistro),
        py::arg("error_previous_target") = false, py::arg("mode") = py::none(),
        py::arg("observer_drive") = py::none(), py::arg("anti_windup") = py::none(),
        py::arg("u_limit") = py::none(), py::arg("plant") = py::none(), py::arg("scenario") = "",
        py::arg("t_end") = defaults.t_end_s,
        "The text of the controller file `pzt export --format FORMAT` writes for these gains\n"
        "(a pzt.Gains, a gains.json path or its dict): converted to `unit`, discretised at\n"
        "`ts` [s]. The options are the program's flags; warnings are UserWarnings.");
}

}  // namespace pzt::python
