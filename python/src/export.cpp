// pzt.export and pzt.verify: a controller file from tuned gains, the text `pzt export` writes
// (export/export_job.hpp: the controller the gains were tuned with, the caller's choices on
// top), and the record of `pzt export --verify` (export/verify.hpp: the file's own law on the
// plant). Their warnings are Python warnings (UserWarning).

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"
#include "pzt/export/export_job.hpp"
#include "pzt/export/verify.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt::python {

namespace {

// The arguments of export and verify beyond the gains: the program's flags, their defaults.
struct ExportRequest {
  std::string format, unit = "um", integral_method = "tustin", derivative_method = "backward-euler",
                      dof = ExportSettings{}.dof, ros_distro = RosDistroName(kDefaultRosDistro),
                      scenario;
  double ts_s = ExportSettings{}.sample_time_s, tf_s = 0.0, t_end_s = ExportSettings{}.t_end_s;
  bool error_previous_target = false;
  std::optional<std::string> mode, observer_drive, anti_windup;
  std::optional<std::pair<double, double>> u_limit;
  py::object plant = py::none();
  // The verification's.
  std::string index = "IAE", initial_state = SampledStartName(VerifyOptions{}.initial_state);
  bool computation_delay = false, verify = false;
  double max_degradation_pct = 50.0;
};

// export's keywords (with_verify: verify and max_degradation too), each once, by name.
ExportRequest Request(const py::kwargs& kwargs, bool with_verify) {
  ExportRequest q;
  const auto text = [](py::handle v) { return v.cast<std::string>(); };
  const auto optional_text = [](py::handle v) {
    return v.is_none() ? std::optional<std::string>() : v.cast<std::string>();
  };
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (k == "format")
      q.format = text(value);
    else if (k == "ts")
      q.ts_s = value.cast<double>();
    else if (k == "unit")
      q.unit = text(value);
    else if (k == "integral_method")
      q.integral_method = text(value);
    else if (k == "derivative_method")
      q.derivative_method = text(value);
    else if (k == "tf")
      q.tf_s = value.cast<double>();
    else if (k == "dof")
      q.dof = text(value);
    else if (k == "ros_distro")
      q.ros_distro = text(value);
    else if (k == "error_previous_target")
      q.error_previous_target = value.cast<bool>();
    else if (k == "mode")
      q.mode = optional_text(value);
    else if (k == "observer_drive")
      q.observer_drive = optional_text(value);
    else if (k == "anti_windup")
      q.anti_windup = optional_text(value);
    else if (k == "u_limit" && !value.is_none())
      q.u_limit = value.cast<std::pair<double, double>>();
    else if (k == "plant")
      q.plant = py::reinterpret_borrow<py::object>(value);
    else if (k == "scenario")
      q.scenario = text(value);
    else if (k == "t_end")
      q.t_end_s = value.cast<double>();
    else if (k == "index")
      q.index = text(value);
    else if (k == "computation_delay")
      q.computation_delay = value.cast<bool>();
    else if (k == "initial_state")
      q.initial_state = text(value);
    else if (k == "verify" && with_verify)
      q.verify = value.cast<bool>();
    else if (k == "max_degradation" && with_verify)
      q.max_degradation_pct = value.cast<double>();
    else if (k != "u_limit")
      throw InvalidArgument("unknown option '" + k + "'");
  }
  if (q.format.empty()) throw InvalidArgument("format= is required: " + ExportFormatNames());
  q.format = FindExportFormat(q.format).name;  // an unknown name throws here
  return q;
}

void Warn(const std::vector<std::string>& warnings) {
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& w : warnings)
    warn(w, py::module_::import("builtins").attr("UserWarning"), 3);
}

ExportPlan Plan(py::handle gains_arg, const ExportRequest& q) {
  std::string path;
  const GainsFile gains = GainsFrom(gains_arg, &path);
  ExportSettings s;
  s.sample_time_s = q.ts_s;
  s.integral_method = ParseDiscreteMethod(q.integral_method);
  s.derivative_method = ParseDiscreteMethod(q.derivative_method);
  if (q.tf_s < 0) ThrowViolation("tf", q.tf_s, ">= 0");
  s.derivative_filter_s = q.tf_s;
  s.unit = ParseLengthUnit(q.unit);
  s.dof = q.dof;
  s.ros_distro = ParseRosDistro(q.ros_distro);
  s.linuxcnc_error_previous_target = q.error_previous_target;
  if (q.mode) s.mode = ParseLoopMode(*q.mode);
  if (q.observer_drive) s.observer_drive = ParseObserverDrive(*q.observer_drive);
  if (q.anti_windup) s.anti_windup = ParseAntiWindup(*q.anti_windup);
  if (q.u_limit) {
    if (!(q.u_limit->first < q.u_limit->second)) throw InvalidArgument("u_limit: needs lo < hi");
    s.u_limit_V = *q.u_limit;
  }
  if (!q.plant.is_none()) s.plant = PlantFrom(q.plant);
  if (!q.scenario.empty()) s.reference = ParseSignalSpec(q.scenario);
  s.t_end_s = q.t_end_s;
  ExportPlan plan = PlanExport(gains, path, s);
  Warn(plan.warnings);
  return plan;
}

// The file's law on the plant, as --verify runs it; the record as the program prints it.
nlohmann::json Verify(const ExportPlan& plan, const ExportRequest& q, VerifyResult* result,
                      VerifyOptions* v) {
  v->scenario = plan.reference;
  v->t_end_s = q.t_end_s;
  v->index = ParseIndexKind(q.index);
  v->target = q.format;
  v->computation_delay = q.computation_delay;
  v->initial_state = ParseSampledStart(q.initial_state);
  *result = VerifyExport(plan.spec, plan.plant, *v);
  Warn(result->warnings);
  return VerificationToJson(*result, *v, q.ts_s);
}

}  // namespace

void RegisterExport(py::module_& m) {
  // pzt.UnusableResult: a verified file that must not be deployed (the program's exit 3).
  static py::exception<std::runtime_error> unusable(m, "UnusableResult", PyExc_RuntimeError);
  m.def("export_formats", [] {
    std::vector<std::string> names;
    for (const ExportFormatInfo& f : ExportFormats()) names.push_back(f.name);
    return names;
  });
  m.def(
      "export",
      [](py::handle gains, const py::kwargs& kwargs) {
        const ExportRequest q = Request(kwargs, true);
        ExportPlan plan = Plan(gains, q);
        if (q.verify) {
          VerifyResult r;
          VerifyOptions v;
          plan.spec.tuning["verification"] = Verify(plan, q, &r, &v);
          const std::string problem = VerifiedExportProblem(r, v, q.max_degradation_pct);
          if (!problem.empty()) {
            PyErr_SetString(unusable.ptr(), problem.c_str());
            throw py::error_already_set();
          }
        }
        return RenderExport(q.format, plan.spec);
      },
      py::arg("gains"),
      "export(gains, *, format, ts=1e-4, unit='um', integral_method='tustin',\n"
      "       derivative_method='backward-euler', tf=0, dof, ros_distro, error_previous_target,\n"
      "       mode, observer_drive, anti_windup, u_limit=(lo, hi), plant, scenario, t_end=1,\n"
      "       verify=False, index='IAE', computation_delay=False, initial_state,\n"
      "       max_degradation=50)\n"
      "The text of the controller file `pzt export --format FORMAT` writes for these gains\n"
      "(a pzt.Gains, a gains.json path or its dict): converted to `unit`, discretised at\n"
      "`ts` [s]. The options are the program's flags; warnings are UserWarnings. verify=True:\n"
      "as --verify, the file's law simulated on the plant, its record in the file's\n"
      "tuning.verification (pzt.verify returns it); a loop unstable under that law, or an\n"
      "index degraded beyond max_degradation [%], raises pzt.UnusableResult.");
  m.def(
      "verify",
      [](py::handle gains, const py::kwargs& kwargs) {
        const ExportRequest q = Request(kwargs, false);
        VerifyResult r;
        VerifyOptions v;
        return ToPython(Verify(Plan(gains, q), q, &r, &v));
      },
      py::arg("gains"),
      "verify(gains, *, format, ts, index='IAE', t_end=1, computation_delay=False,\n"
      "       initial_state, and export's other options)\n"
      "The record `pzt export --format FORMAT --verify` prints (--verification writes it): the\n"
      "file's own law at ts on the plant against the continuous design, from initial_state\n"
      "('rest' or 'first-command'), comparing `index`; computation_delay: the command of a\n"
      "sample applied one sample later.");
}

}  // namespace pzt::python
