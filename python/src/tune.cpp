// pzt.tune and pzt.Gains: PID gains of the continuous stage loop by a tuner chosen by name, as
// `pzt tune` computes them (tune/pid_problem.hpp, tune/tuner.hpp); Gains.to_dict() is the
// gains.json the program writes, its tuning record the program's (tune/tune_record.hpp).

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>

#include "bindings.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/target_tuning.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/tune/callbacks.hpp"
#include "pzt/tune/pid_problem.hpp"
#include "pzt/tune/tune_record.hpp"
#include "pzt/tune/tuner.hpp"

namespace pzt::python {

namespace {

struct Gains {
  GainsFile file;
};

// progress(evaluations, budget, best) after every evaluation; returning False stops the run.
// Tuners may evaluate on worker threads: the call takes the interpreter lock, and the first
// exception it raises stops the run and is raised again by tune().
class PythonProgress : public tune::Callback {
 public:
  explicit PythonProgress(py::function progress) : progress_(std::move(progress)) {}
  tune::CallbackAction OnEvaluation(const tune::EvaluationEvent& event) override {
    py::gil_scoped_acquire locked;
    if (error_) return tune::CallbackAction::kStop;
    try {
      const py::object answer = progress_(event.evaluations, event.budget, event.best);
      if (!answer.is_none() && !answer.cast<bool>()) return tune::CallbackAction::kStop;
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
      return tune::CallbackAction::kStop;
    }
    return tune::CallbackAction::kContinue;
  }
  void RaiseIfFailed() {
    if (error_) throw *error_;
  }

 private:
  py::function progress_;
  std::unique_ptr<py::error_already_set> error_;
};

// The tuner's hyperparameters as the program's --param values: "k=v" pieces.
std::vector<std::string> ParamList(py::handle params) {
  std::vector<std::string> list;
  if (params.is_none()) return list;
  if (py::isinstance<py::str>(params)) return {params.cast<std::string>()};
  if (py::isinstance<py::dict>(params)) {
    for (const auto& [key, value] : params.cast<py::dict>())
      list.push_back(py::str(key).cast<std::string>() + "=" + py::str(value).cast<std::string>());
    return list;
  }
  for (py::handle item : params) list.push_back(py::str(item).cast<std::string>());
  return list;
}

// The target's options (pzt tune --target and its flags, '_' for '-'); None or "" as target:
// the continuous loop.
TargetTuningOptions TargetOptions(const py::kwargs& kwargs) {
  TargetTuningOptions t;
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (k == "target")
      t.target = value.is_none() ? "" : value.cast<std::string>();
    else if (k == "ts")
      t.ts_s = value.cast<double>();
    else if (k == "computation_delay")
      t.computation_delay = value.cast<bool>();
    else if (k == "ros_distro")
      t.ros_distro = value.cast<std::string>();
    else if (k == "error_previous_target")
      t.error_previous_target = value.cast<bool>();
    else if (k == "tf")
      t.tf_s = value.cast<double>();
    else if (k == "max_du_rms")
      t.max_du_rms_V_per_s = value.cast<double>();
    else if (k == "max_ringing_pp")
      t.max_peak_to_peak_V = value.cast<double>();
    else if (k == "max_crossover")
      t.max_crossover_rad_per_s = value.cast<double>();
    else if (k == "derivative_noise")
      t.derivative_noise_V = value.cast<double>();
    else if (k == "ringing_penalty")
      t.ringing_penalty = value.cast<double>();
    else if (k == "sensor_noise")
      t.sensor_noise_m = value.cast<double>();
    else if (k == "sensor_quantum")
      t.sensor_quantum_m = value.cast<double>();
    else if (k == "sensor_seed")
      t.sensor_seed = value.cast<std::uint64_t>();
    else if (k == "initial_state")
      t.initial_state = value.cast<std::string>();
    else
      throw InvalidArgument("tune: unknown option '" + k + "'");
  }
  if (!t.active() && kwargs.size() > (kwargs.contains("target") ? 1u : 0u))
    throw InvalidArgument("tune: the target's options need target=FORMAT");
  return t;
}

std::shared_ptr<Gains> RunTune(py::handle plant, py::handle model, const std::string& tuner_name,
                               const std::string& index, long budget, std::uint64_t seed,
                               int threads, py::handle params, const std::string& bounds,
                               py::handle u_limit, const std::string& anti_windup,
                               const std::string& mode, const std::vector<std::string>& scenarios,
                               double t_end_s, const std::string& index_unit,
                               double max_overshoot_pct, long patience, int robust_plants,
                               const std::string& robust_stat, std::uint64_t robust_seed,
                               int robust_check, py::object progress,
                               const py::kwargs& target_options) {
  const TargetTuningOptions target = TargetOptions(target_options);
  LoopSpec<double> base;
  if (!plant.is_none()) base.plant = PlantFrom(plant);
  base.model = model.is_none() ? base.plant : PlantFrom(model);
  ControllerOptions& c = base.controller;
  c.mode = ParseLoopMode(mode);
  c.anti_windup = ParseAntiWindup(anti_windup);
  if (!u_limit.is_none()) {
    const auto range = u_limit.cast<std::pair<py::object, py::object>>();
    const double inf = std::numeric_limits<double>::infinity();
    c.u_min_V = range.first.is_none() ? -inf : range.first.cast<double>();
    c.u_max_V = range.second.is_none() ? inf : range.second.cast<double>();
    if (!(c.u_min_V < c.u_max_V)) throw InvalidArgument("u_limit: needs lo < hi");
  }
  tune::PidObjectiveOptions objective;
  objective.index = ParseIndexKind(index);
  objective.error_unit = ParseErrorUnit(index_unit);
  objective.scenarios.clear();
  for (const std::string& text :
       scenarios.empty() ? std::vector<std::string>{tune::Scenario{}.spec} : scenarios) {
    tune::Scenario s;
    s.spec = text;
    s.t_end_s = t_end_s;
    objective.scenarios.push_back(s);
  }
  objective.max_overshoot_pct = max_overshoot_pct;
  objective.integrator.relative_tolerance = objective.integrator.absolute_tolerance =
      IntegratorOptions{}.relative_tolerance;  // as the program's --tolerance sets both
  objective.Validate();
  const tune::PidProblem problem(
      base, objective, bounds.empty() ? tune::DefaultGainBounds() : tune::ParseGainBounds(bounds));
  tune::TuneOptions options;
  options.seed = seed;
  options.max_evaluations = budget;
  options.threads = threads;
  options.Validate(3);
  const std::vector<std::string> param_list = ParamList(params);
  std::string joined;
  for (const std::string& p : param_list) joined += (joined.empty() ? "" : ",") + p;
  const auto tuner =
      tune::CreateTuner(tuner_name, tune::Parameters::Parse(joined), options.max_evaluations);
  std::unique_ptr<PythonProgress> callback;
  std::vector<tune::Callback*> callbacks;
  if (patience < 0)
    throw InvalidArgument("patience = " + std::to_string(patience) + ": must be >= 0");
  if (!progress.is_none()) {
    callback = std::make_unique<PythonProgress>(progress.cast<py::function>());
    callbacks.push_back(callback.get());
  }
  std::optional<tune::PlateauStop> plateau;  // after progress, as the program's --patience
  if (patience > 0) callbacks.push_back(&plateau.emplace(patience));
  // robust: the same problem on plants drawn from the fit's uncertainty, as --robust N.
  std::unique_ptr<tune::RobustProblem> robust;
  std::optional<tune::PlantDistribution> distribution;
  tune::RobustOptions robust_options;
  if (robust_plants < 0)
    throw InvalidArgument("robust = " + std::to_string(robust_plants) + ": must be >= 0");
  if (robust_plants == 0 && robust_stat != "mean")
    throw InvalidArgument("robust_stat needs robust=N");
  if (robust_plants > 0) {
    if (plant.is_none()) throw InvalidArgument("robust needs plant= a fit (with its uncertainty)");
    if (robust_check < 1)
      throw InvalidArgument("robust_check = " + std::to_string(robust_check) + ": must be >= 1");
    std::string where;
    const nlohmann::json fit_json = FitJsonFrom(plant, &where);
    distribution = tune::PlantDistribution::FromFitJson(fit_json, where);
    if (distribution->conditional)
      PyErr_WarnEx(PyExc_UserWarning,
                   (where + ": the fit does not explain its log (see its diagnostics), so it "
                            "withholds its intervals; the robust draw uses its "
                            "conditional_uncertainty, which holds only if the model is right")
                       .c_str(),
                   1);
    robust_options.plants = robust_plants;
    robust_options.statistic = tune::RobustStatistic::Parse(robust_stat);
    robust_options.seed = robust_seed;
    robust_options.Validate();
    robust = std::make_unique<tune::RobustProblem>(
        *distribution, robust_options,
        [&](const StageParams& drawn) -> std::unique_ptr<tune::Problem> {
          LoopSpec<double> spec = base;
          spec.plant = drawn;
          if (target.active()) return BuildTargetProblem(target, spec, objective, problem.bounds());
          return std::make_unique<tune::PidProblem>(spec, objective, problem.bounds());
        });
  }
  // target: the sampled-data loop it runs, as --target; the continuous problem still
  // describes the design in the record.
  const auto target_problem =
      target.active() ? BuildTargetProblem(target, base, objective, problem.bounds()) : nullptr;
  const tune::Problem* minimised = &problem;
  if (target_problem) minimised = target_problem.get();
  if (robust) minimised = robust.get();
  tune::TuneResult r;
  {
    py::gil_scoped_release unlocked;
    r = tune::Minimize(*tuner, *minimised, options, callbacks);
  }
  if (callback) callback->RaiseIfFailed();
  auto gains = std::make_shared<Gains>();
  GainsFile& g = gains->file;
  g.gains = {r.x[0], r.x[1], r.x[2]};
  g.controller = base.controller;
  g.has_plant = g.has_observer_model = true;
  g.plant = base.plant;
  g.observer_model = base.model;
  // The continuous loop starts h = 0 at its first command; a target loop as asked.
  g.initial_state = target.active() ? target.initial_state : "first-command";
  g.target = TargetToJson(target);
  g.tuning = tune::TuneRecordJson({tuner_name, param_list, seed, threads, budget}, base.controller,
                                  problem, r, problem.Analyse(g.gains));
  if (target_problem)
    g.tuning["target_run"] = TargetAnalysisJson(
        *target_problem, g.gains, TargetDerivativeFilter(target, g.gains, base.model.d_m_per_V));
  if (robust) {
    g.tuning["robust"] = tune::RobustJson(robust_options);
    g.tuning["robust"]["check"] = tune::RobustCheckJson(*distribution, robust_check, robust_seed,
                                                        base, objective, problem.bounds(), g.gains);
  }
  return gains;
}

}  // namespace

GainsFile GainsFrom(py::handle gains, std::string* path) {
  if (py::isinstance<Gains>(gains)) {
    *path = "<pzt.Gains>";
    return gains.cast<const Gains&>().file;
  }
  if (py::isinstance<py::dict>(gains)) {
    *path = "<gains dict>";
    return GainsFileFromJson(ToJson(gains), *path);
  }
  *path = PathOf(gains);
  return ReadGainsFile(*path);
}

void RegisterTune(py::module_& m) {
  py::class_<Gains, std::shared_ptr<Gains>>(
      m, "Gains", "Tuned gains with the controller and plant they were tuned on (gains.json)")
      .def_property_readonly("kp", [](const Gains& g) { return g.file.gains.kp; })
      .def_property_readonly("ki", [](const Gains& g) { return g.file.gains.ki; })
      .def_property_readonly("kd", [](const Gains& g) { return g.file.gains.kd; })
      .def_property_readonly(
          "cost",
          [](const Gains& g) { return ToPython(g.file.tuning.value("cost", nlohmann::json())); })
      .def_property_readonly(
          "history",
          [](const Gains& g) {
            std::vector<double> evaluations, best;
            for (const auto& h : g.file.tuning.value("history", nlohmann::json::array())) {
              evaluations.push_back(h.at("evaluations").get<double>());
              best.push_back(h.at("best").get<double>());
            }
            return py::make_tuple(ToArray(std::move(evaluations)), ToArray(std::move(best)));
          },
          "(evaluations, best): the best cost after each improvement")
      .def("to_dict", [](const Gains& g) { return ToPython(GainsFileToJson(g.file)); })
      .def(
          "save", [](const Gains& g, py::handle path) { WriteGainsFile(PathOf(path), g.file); },
          py::arg("path"), "Write gains.json (for pzt export / simulate --gains)")
      .def_static(
          "load",
          [](py::handle path) {
            std::string where;
            return std::make_shared<Gains>(Gains{GainsFrom(path, &where)});
          },
          py::arg("path"))
      .def("__repr__", [](const Gains& g) {
        return "<pzt.Gains Kp " + std::to_string(g.file.gains.kp) + " Ki " +
               std::to_string(g.file.gains.ki) + " Kd " + std::to_string(g.file.gains.kd) + ">";
      });
  m.def("tuner_names", &tune::TunerNames);
  m.def("tune", &RunTune, py::kw_only(), py::arg("plant") = py::none(),
        py::arg("model") = py::none(), py::arg("tuner"), py::arg("index"),
        py::arg("budget") = tune::TuneOptions{}.max_evaluations,
        py::arg("seed") = tune::TuneOptions{}.seed, py::arg("threads") = 1,
        py::arg("params") = py::none(), py::arg("bounds") = "", py::arg("u_limit") = py::none(),
        py::arg("anti_windup") = "clamping", py::arg("mode") = "hybrid",
        py::arg("scenarios") = std::vector<std::string>{}, py::arg("t_end") = 1.0,
        py::arg("index_unit") = "V",
        py::arg("max_overshoot") = std::numeric_limits<double>::infinity(), py::arg("patience") = 0,
        py::arg("robust") = 0, py::arg("robust_stat") = "mean",
        py::arg("robust_seed") = tune::RobustOptions{}.seed, py::arg("robust_check") = 20,
        py::arg("progress") = py::none(),
        "Tune the PID gains of the stage loop as `pzt tune` does (same seed, same gains).\n"
        "plant / model: a pzt.Fit, a fit.json or stage file, or a dict (default: the thesis\n"
        "stage; model: what the observer assumes, default the plant). tuner: pzt.tuner_names().\n"
        "params: the tuner's hyperparameters ({name: value} or 'k=v,...'). bounds:\n"
        "'KP_LO:KP_HI,KI_LO:KI_HI,KD_LO:KD_HI'. u_limit: (lo, hi) [V]. scenarios: reference\n"
        "specs ('step:amplitude=80'). progress(evaluations, budget, best): called after every\n"
        "evaluation; returning False stops the run. patience: stop after this many\n"
        "evaluations without improvement (0: never; termination 'callback-stop').\n"
        "robust=N: minimise robust_stat (mean, worst, cvar:ALPHA, nominal) of the cost over N\n"
        "plants drawn (robust_seed) from the plant fit's uncertainty; the record's 'robust'\n"
        "checks the gains on robust_check fresh plants (as pzt tune --robust).\n"
        "target=FORMAT: tune the sampled-data loop that export target runs (as --target), with\n"
        "its options ts, computation_delay, ros_distro, error_previous_target, tf, max_du_rms,\n"
        "max_ringing_pp, max_crossover, derivative_noise, ringing_penalty, sensor_noise,\n"
        "sensor_quantum, sensor_seed, initial_state ('rest' or 'first-command').");
}

}  // namespace pzt::python
