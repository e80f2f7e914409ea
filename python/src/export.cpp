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

// The arguments of export and verify beyond the gains: the program's flags.
struct ExportRequest {
  std::string format, unit, integral_method, derivative_method, dof, ros_distro, scenario;
  double ts_s = 0.0, tf_s = 0.0, t_end_s = 0.0;
  bool error_previous_target = false;
  std::optional<std::string> mode, observer_drive, anti_windup;
  std::optional<std::pair<double, double>> u_limit;
  py::object plant;
  std::string index, initial_state;  // of the verification
  bool computation_delay = false;
};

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

// Registered on both functions: the export options, then the verification's.
template <bool kWithVerify, typename Function>
void DefineWithExportArguments(py::module_& m, const char* name, Function f, const char* doc) {
  const ExportSettings defaults;
  const std::string start = SampledStartName(VerifyOptions{}.initial_state);
  if constexpr (kWithVerify) {
    m.def(name, f, py::arg("gains"), py::kw_only(), py::arg("format"),
          py::arg("ts") = defaults.sample_time_s, py::arg("unit") = "um",
          py::arg("integral_method") = "tustin", py::arg("derivative_method") = "backward-euler",
          py::arg("tf") = 0.0, py::arg("dof") = defaults.dof,
          py::arg("ros_distro") = RosDistroName(kDefaultRosDistro),
          py::arg("error_previous_target") = false, py::arg("mode") = py::none(),
          py::arg("observer_drive") = py::none(), py::arg("anti_windup") = py::none(),
          py::arg("u_limit") = py::none(), py::arg("plant") = py::none(), py::arg("scenario") = "",
          py::arg("t_end") = defaults.t_end_s, py::arg("index") = "IAE",
          py::arg("computation_delay") = false, py::arg("initial_state") = start,
          py::arg("verify") = false, py::arg("max_degradation") = 50.0, doc);
  } else {
    m.def(name, f, py::arg("gains"), py::kw_only(), py::arg("format"),
          py::arg("ts") = defaults.sample_time_s, py::arg("unit") = "um",
          py::arg("integral_method") = "tustin", py::arg("derivative_method") = "backward-euler",
          py::arg("tf") = 0.0, py::arg("dof") = defaults.dof,
          py::arg("ros_distro") = RosDistroName(kDefaultRosDistro),
          py::arg("error_previous_target") = false, py::arg("mode") = py::none(),
          py::arg("observer_drive") = py::none(), py::arg("anti_windup") = py::none(),
          py::arg("u_limit") = py::none(), py::arg("plant") = py::none(), py::arg("scenario") = "",
          py::arg("t_end") = defaults.t_end_s, py::arg("index") = "IAE",
          py::arg("computation_delay") = false, py::arg("initial_state") = start, doc);
  }
}

ExportRequest Request(const std::string& format, double ts_s, const std::string& unit,
                      const std::string& integral_method, const std::string& derivative_method,
                      double tf_s, const std::string& dof, const std::string& ros_distro,
                      bool error_previous_target, std::optional<std::string> mode,
                      std::optional<std::string> observer_drive,
                      std::optional<std::string> anti_windup,
                      std::optional<std::pair<double, double>> u_limit, py::handle plant,
                      const std::string& scenario, double t_end_s, const std::string& index,
                      bool computation_delay, const std::string& initial_state) {
  ExportRequest q;
  q.format = FindExportFormat(format).name;  // an unknown name throws here
  q.ts_s = ts_s;
  q.unit = unit;
  q.integral_method = integral_method;
  q.derivative_method = derivative_method;
  q.tf_s = tf_s;
  q.dof = dof;
  q.ros_distro = ros_distro;
  q.error_previous_target = error_previous_target;
  q.mode = std::move(mode);
  q.observer_drive = std::move(observer_drive);
  q.anti_windup = std::move(anti_windup);
  q.u_limit = u_limit;
  q.plant = py::reinterpret_borrow<py::object>(plant);
  q.scenario = scenario;
  q.t_end_s = t_end_s;
  q.index = index;
  q.computation_delay = computation_delay;
  q.initial_state = initial_state;
  return q;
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
  DefineWithExportArguments<true>(
      m, "export",
      [](py::handle gains, const std::string& format, double ts_s, const std::string& unit,
         const std::string& integral_method, const std::string& derivative_method, double tf_s,
         const std::string& dof, const std::string& ros_distro, bool error_previous_target,
         std::optional<std::string> mode, std::optional<std::string> observer_drive,
         std::optional<std::string> anti_windup, std::optional<std::pair<double, double>> u_limit,
         py::handle plant, const std::string& scenario, double t_end_s, const std::string& index,
         bool computation_delay, const std::string& initial_state, bool verify,
         double max_degradation_pct) {
        const ExportRequest q =
            Request(format, ts_s, unit, integral_method, derivative_method, tf_s, dof, ros_distro,
                    error_previous_target, mode, observer_drive, anti_windup, u_limit, plant,
                    scenario, t_end_s, index, computation_delay, initial_state);
        ExportPlan plan = Plan(gains, q);
        if (verify) {
          VerifyResult r;
          VerifyOptions v;
          plan.spec.tuning["verification"] = Verify(plan, q, &r, &v);
          const std::string problem = VerifiedExportProblem(r, v, max_degradation_pct);
          if (!problem.empty()) {
            PyErr_SetString(unusable.ptr(), problem.c_str());
            throw py::error_already_set();
          }
        }
        return RenderExport(q.format, plan.spec);
      },
      "The text of the controller file `pzt export --format FORMAT` writes for these gains\n"
      "(a pzt.Gains, a gains.json path or its dict): converted to `unit`, discretised at\n"
      "`ts` [s]. The options are the program's flags; warnings are UserWarnings. verify=True:\n"
      "as --verify, the file's law simulated on the plant, its record in the file's\n"
      "tuning.verification (pzt.verify returns it); a loop unstable under that law, or an\n"
      "index degraded beyond max_degradation [%], raises pzt.UnusableResult.");
  DefineWithExportArguments<false>(
      m, "verify",
      [](py::handle gains, const std::string& format, double ts_s, const std::string& unit,
         const std::string& integral_method, const std::string& derivative_method, double tf_s,
         const std::string& dof, const std::string& ros_distro, bool error_previous_target,
         std::optional<std::string> mode, std::optional<std::string> observer_drive,
         std::optional<std::string> anti_windup, std::optional<std::pair<double, double>> u_limit,
         py::handle plant, const std::string& scenario, double t_end_s, const std::string& index,
         bool computation_delay, const std::string& initial_state) {
        const ExportRequest q =
            Request(format, ts_s, unit, integral_method, derivative_method, tf_s, dof, ros_distro,
                    error_previous_target, mode, observer_drive, anti_windup, u_limit, plant,
                    scenario, t_end_s, index, computation_delay, initial_state);
        VerifyResult r;
        VerifyOptions v;
        return ToPython(Verify(Plan(gains, q), q, &r, &v));
      },
      "The record `pzt export --format FORMAT --verify` prints (--verification writes it): the\n"
      "file's own law at ts on the plant against the continuous design, from initial_state\n"
      "('rest' or 'first-command'), comparing `index`; computation_delay: the command of a\n"
      "sample applied one sample later. The other arguments as pzt.export's.");
}

}  // namespace pzt::python
