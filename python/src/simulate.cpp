// pzt.simulate: one run of the stage loop, as `pzt simulate` runs it (core/simulation.hpp), the
// trace as numpy arrays (moved out of the run, not copied).

#include <pybind11/stl.h>

#include <limits>
#include <optional>

#include "bindings.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/simulation.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"

namespace pzt::python {

namespace {

py::dict Simulate(py::handle plant, py::handle model, py::handle gains, std::optional<double> kp,
                  std::optional<double> ki, std::optional<double> kd,
                  const std::optional<std::string>& mode, const std::string& signal, double t_end_s,
                  double sample_interval_s, const std::optional<std::pair<double, double>>& u_limit,
                  const std::string& integrator, double tolerance) {
  LoopSpec<double> spec;
  if (!plant.is_none()) spec.plant = PlantFrom(plant);
  spec.model = model.is_none() ? spec.plant : PlantFrom(model);
  if (!gains.is_none()) {
    if (kp || ki || kd) throw InvalidArgument("give either gains or kp/ki/kd, not both");
    std::string path;
    const GainsFile g = GainsFrom(gains, &path);
    spec.gains = g.gains;
    if (g.missing.empty()) spec.controller = g.controller;
  } else {
    spec.gains = {kp.value_or(PidGains{}.kp), ki.value_or(PidGains{}.ki),
                  kd.value_or(PidGains{}.kd)};
  }
  if (mode) spec.controller.mode = ParseLoopMode(*mode);
  if (u_limit) {
    if (!(u_limit->first < u_limit->second)) throw InvalidArgument("u_limit: needs lo < hi");
    std::tie(spec.controller.u_min_V, spec.controller.u_max_V) = *u_limit;
  }
  spec.reference = ParseSignalSpec(signal);
  spec = PrepareLoopSpec(spec);
  SimulationOptions options;
  options.t_end_s = t_end_s;
  options.output.interval_s = sample_interval_s;
  options.integrator.method = ParseIntegratorMethod(integrator);
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance = tolerance;
  options.integrator.Validate();
  options.Validate();
  Trace trace;
  SimulationResult result;
  {
    py::gil_scoped_release unlocked;
    result = SimulateTrace(spec, options, &trace);
  }
  py::dict out;
  out["t_s"] = ToArray(std::move(trace.t_s));
  out["u_ref_V"] = ToArray(std::move(trace.u_ref_V));
  out["u_V"] = ToArray(std::move(trace.u_V));
  out["x_m"] = ToArray(std::move(trace.x_m));
  out["h_m"] = ToArray(std::move(trace.h_m));
  out["hhat_m"] = ToArray(std::move(trace.hhat_m));
  out["e_V"] = ToArray(std::move(trace.e_V));
  out["indices"] = ToPython(IndicesToJson(result.indices));
  out["integration"] = ToPython(IntegrationToJson(result.stats));
  out["ok"] = result.ok();
  return out;
}

}  // namespace

void RegisterSimulate(py::module_& m) {
  m.def("simulate", &Simulate, py::kw_only(), py::arg("plant") = py::none(),
        py::arg("model") = py::none(), py::arg("gains") = py::none(), py::arg("kp") = py::none(),
        py::arg("ki") = py::none(), py::arg("kd") = py::none(), py::arg("mode") = py::none(),
        py::arg("signal") = "step:amplitude=80", py::arg("t_end") = 1.0,
        py::arg("sample_interval") = 1e-5, py::arg("u_limit") = py::none(),
        py::arg("integrator") = "expcol",
        py::arg("tolerance") = IntegratorOptions{}.relative_tolerance,
        "One run of the stage loop as `pzt simulate` runs it. plant / model as for tune;\n"
        "gains: a pzt.Gains or gains.json (its controller too), else kp/ki/kd; signal: the\n"
        "reference spec. Returns {t_s, u_ref_V, u_V, x_m, h_m, hhat_m, e_V: arrays, indices\n"
        "(of e in V), integration, ok}.");
}

}  // namespace pzt::python
