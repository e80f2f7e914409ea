// pzt.identify and pzt.Fit: the fit `pzt identify` makes (identify/identify.hpp), with the
// same validation, baseline and warnings, so that Fit.to_dict() is the program's fit.json
// (the plots of --report stay the program's: Fit.validation_predictions holds their data).
// Both run the identify library's workflow (pzt/identify/workflow.hpp).

#include <glog/logging.h>
#include <pybind11/stl.h>

#include <cstdio>

#include "bindings.hpp"
#include "logs.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/fit_json.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/log_prediction.hpp"
#include "pzt/identify/workflow.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/memory_limit.hpp"

namespace pzt::python {

namespace {

using namespace pzt::identify;

struct Fit {
  IdentifyResult result;
  nlohmann::json json;
  // Per validation log: the model's prediction from its input alone (what --report plots).
  std::vector<std::vector<double>> validation_predictions_m;
};

struct FitRequest {
  std::string model = kDefaultModel, initial_state = "auto", input_hold = "linear";
  std::string loss = "none", gaps = "split", spec_file, max_memory = "available";
  std::vector<std::string> assignments_fix, assignments_start, assignments_bounds, free;
  IdentifyOptions options;
  GapOptions gap_options;
  py::object validate = py::none(), validate_periodic = py::none();
  py::kwargs read;
};

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// {"m": 1e-3} or ["m=1e-3"] as the program's name=value assignments; bounds (lo, hi) with None
// for no bound as name=lo:hi.
std::vector<std::string> Assignments(py::handle given, bool bounds) {
  std::vector<std::string> out;
  if (!py::isinstance<py::dict>(given)) {
    for (py::handle item : given) out.push_back(py::str(item));
    return out;
  }
  for (const auto& [key, value] : given.cast<py::dict>()) {
    std::string text = py::str(key).cast<std::string>() + "=";
    if (!bounds) {
      text += Number(value.cast<double>());
    } else {
      if (py::len(value) != 2) throw InvalidArgument("bounds: expected name: (lo, hi)");
      const py::handle lo = value[py::int_(0)], hi = value[py::int_(1)];
      text += (lo.is_none() ? "" : Number(lo.cast<double>())) + ":" +
              (hi.is_none() ? "" : Number(hi.cast<double>()));
    }
    out.push_back(text);
  }
  return out;
}

FitRequest ParseRequest(const py::kwargs& kwargs) {
  FitRequest r;
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    auto& o = r.options;
    if (k == "model")
      r.model = value.cast<std::string>();
    else if (k == "initial_state")
      r.initial_state = value.cast<std::string>();
    else if (k == "input_hold")
      r.input_hold = value.cast<std::string>();
    else if (k == "loss")
      r.loss = value.cast<std::string>();
    else if (k == "loss_scale")
      o.loss_scale_m = value.cast<double>();
    else if (k == "skip_samples")
      o.skip_samples = value.cast<size_t>();
    else if (k == "gaps")
      r.gaps = value.cast<std::string>();
    else if (k == "gap_factor")
      r.gap_options.gap_factor = value.cast<double>();
    else if (k == "screening_starts")
      o.screening_starts = value.cast<int>();
    else if (k == "always_search")
      o.always_search = value.cast<bool>();
    else if (k == "multistart")
      o.multistart = value.cast<int>();
    else if (k == "seed")
      o.seed = value.cast<uint64_t>();
    else if (k == "max_iterations")
      o.max_iterations = value.cast<int>();
    else if (k == "threads")
      o.threads = value.cast<int>();
    else if (k == "spec")
      r.spec_file = PathOf(value);
    else if (k == "free")
      r.free = py::isinstance<py::str>(value) ? std::vector<std::string>{value.cast<std::string>()}
                                              : value.cast<std::vector<std::string>>();
    else if (k == "fix")
      r.assignments_fix = Assignments(value, false);
    else if (k == "start")
      r.assignments_start = Assignments(value, false);
    else if (k == "bounds")
      r.assignments_bounds = Assignments(value, true);
    else if (k == "validate")
      r.validate = py::reinterpret_borrow<py::object>(value);
    else if (k == "max_memory")
      r.max_memory = py::str(value).cast<std::string>();
    else if (k == "validate_periodic")
      r.validate_periodic = py::reinterpret_borrow<py::object>(value);
    else
      r.read[key] = value;  // a log-reading option; ReadOptions refuses unknown ones
  }
  return r;
}

ParameterSpec BuildSpec(const FitRequest& r) {
  ParameterSpec spec(FindModel(r.model));
  if (!r.spec_file.empty()) ApplySpecJson(ReadJsonFile(r.spec_file), r.spec_file, &spec);
  for (const std::string& item : r.free) {
    size_t begin = 0;
    while (begin <= item.size()) {
      const size_t comma = std::min(item.find(',', begin), item.size());
      if (comma > begin) spec.Free(item.substr(begin, comma - begin));
      begin = comma + 1;
    }
  }
  for (const std::string& text : r.assignments_fix) ApplyAssignment(text, "fix", &spec);
  for (const std::string& text : r.assignments_start) ApplyAssignment(text, "start", &spec);
  for (const std::string& text : r.assignments_bounds) ApplyAssignment(text, "bounds", &spec);
  spec.Validate();
  return spec;
}

std::shared_ptr<Fit> RunIdentify(py::handle logs_arg, const py::kwargs& kwargs) {
  FLAGS_minloglevel = google::GLOG_FATAL;  // the fit reports a rank-deficient covariance itself
  FitRequest r = ParseRequest(kwargs);
  const LogReadOptions read = ReadOptions(r.read);
  IdentifyOptions& options = r.options;
  options.loss = ParseLossKind(r.loss);
  options.initial_state = ParseInitialStateChoice(r.initial_state);
  options.model.input_hold = ParseInputHold(r.input_hold);
  options.Validate();
  r.gap_options.handling = ParseGapHandling(r.gaps);
  r.gap_options.min_segment_samples = read.min_samples;
  r.gap_options.Validate();
  const ParameterSpec spec = BuildSpec(r);
  IdentifyLogs logs;
  logs.fit = LogsFrom(logs_arg, read, "logs");
  if (!r.validate.is_none()) logs.validation = LogsFrom(r.validate, read, "validate");
  if (!r.validate_periodic.is_none())
    logs.periodic = LogsFrom(r.validate_periodic, read, "validate_periodic");
  IdentifyWorkflowOptions workflow;
  workflow.fit = options;
  workflow.gaps = r.gap_options;
  workflow.Validate();
  const PreparedIdentifyLogs prepared = PrepareIdentifyLogs(std::move(logs), *spec.model, workflow);
  // As --max-memory: refused before the fit, the logs read counted against a given size.
  size_t samples = 0;
  double read_bytes = 0.0;
  for (const StageLog& log : prepared.logs.fit) samples += log.size();
  for (const auto* set : {&prepared.logs.fit, &prepared.logs.validation, &prepared.logs.periodic})
    for (const StageLog& log : *set)
      read_bytes += double(log.size()) * (3 * sizeof(double) + sizeof(int));
  CheckMemoryLimit(r.max_memory, "max_memory", "the fit of " + std::to_string(samples) + " samples",
                   IdentifyMemory_bytes(prepared.logs.fit, spec, options), read_bytes,
                   "fit a shorter or decimated log, free memory, or raise max_memory");
  auto fit = std::make_shared<Fit>();
  IdentifyWorkflowResult run;
  {
    py::gil_scoped_release unlocked;
    run = RunIdentifyWorkflow(prepared, spec, workflow);
  }
  fit->result = std::move(run.fit);
  fit->json = std::move(run.fit_json);
  fit->validation_predictions_m = std::move(run.validation_predictions_m);
  return fit;
}

// The fitted model's output for an input: the nuisance values and initial state of fit log
// `log`, or (log = None) from rest with h0 = 0, no offset and the fitted delay.
py::array_t<double> Predict(const Fit& fit, py::handle t_s, py::handle u, py::object log_index) {
  const IdentifyResult& r = fit.result;
  StageLog log;
  log.file = "<predict>";
  log.t_s = ToVector(t_s, "predict: t_s");
  log.u_V = ToVector(u, "predict: u");
  log.y_m.assign(log.t_s.size(), 0.0);
  log.line.assign(log.t_s.size(), 0);
  CheckStageLog(log, 2);
  std::vector<double> nuisance(3 + r.model->InitialStates().size(), 0.0);
  InitialStateKind kind = InitialStateKind::kRest;
  if (log_index.is_none()) {
    nuisance[2] = r.logs.front().delay_s;
  } else {
    const size_t i = log_index.cast<size_t>();
    if (i >= r.logs.size())
      throw InvalidArgument("predict: log " + std::to_string(i) + " of a fit of " +
                            std::to_string(r.logs.size()) + " logs");
    const LogFit& f = r.logs[i];
    nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
    nuisance.insert(nuisance.end(), f.state0.begin(), f.state0.end());
    kind = f.initial_state;
  }
  return ToArray(PredictOutput(*r.model, r.values, log, nuisance, kind, r.model_options));
}

py::object Member(const nlohmann::json& j, const char* key) {
  return j.contains(key) ? ToPython(j.at(key)) : py::none();
}

}  // namespace

nlohmann::json FitJsonFrom(py::handle plant, std::string* where) {
  if (py::isinstance<Fit>(plant)) {
    *where = "<pzt.Fit>";
    return plant.cast<const Fit&>().json;
  }
  if (py::isinstance<py::dict>(plant)) {
    *where = "<plant dict>";
    return ToJson(plant);
  }
  *where = PathOf(plant);
  return ReadJsonFile(*where);
}

StageParams PlantFrom(py::handle plant) {
  if (py::isinstance<Fit>(plant)) return StageFromJson(plant.cast<const Fit&>().json, "<pzt.Fit>");
  if (py::isinstance<py::dict>(plant)) return StageFromJson(ToJson(plant), "<plant dict>");
  const std::string path = PathOf(plant);
  return StageFromJson(ReadJsonFile(path), path);
}

void RegisterIdentify(py::module_& m) {
  py::class_<Fit, std::shared_ptr<Fit>>(
      m, "Fit", "The fit of pzt.identify; to_dict() is the program's fit.json.")
      .def_property_readonly("model", [](const Fit& f) { return f.result.model->Tag(); })
      .def_property_readonly("parameters",
                             [](const Fit& f) { return ToPython(f.json.at("parameters")); })
      .def_property_readonly("free", [](const Fit& f) { return f.result.free; })
      .def_property_readonly("std_error", [](const Fit& f) { return Member(f.json, "std_error"); })
      .def_property_readonly(
          "intervals", [](const Fit& f) { return Member(f.json, "ci95"); },
          "95 % intervals {name: [lo, hi]} of the free parameters (None when withheld: "
          "diagnostics say why)")
      .def_property_readonly("diagnostics",
                             [](const Fit& f) { return ToPython(f.json.at("diagnostics")); })
      .def_property_readonly("warnings", [](const Fit& f) { return f.result.diagnostics.warnings; })
      .def_property_readonly("logs", [](const Fit& f) { return ToPython(f.json.at("logs")); })
      .def_property_readonly("converged", [](const Fit& f) { return f.result.converged; })
      .def_property_readonly(
          "validation_predictions",
          [](py::object self) {
            py::list out;
            for (const auto& p : self.cast<const Fit&>().validation_predictions_m)
              out.append(ViewArray(p, self));
            return out;
          },
          "Per validation log: the displacement [m] the model predicts from its input alone\n"
          "(what pzt identify --report plots against the measured one)")
      .def("predict", &Predict, py::arg("t_s"), py::arg("u"), py::arg("log") = py::none(),
           "Displacement [m] the fitted model predicts for input u at times t_s: from rest\n"
           "(no hysteresis, no offset) with the fitted delay, or with fit log `log`'s offset,\n"
           "drift, delay and initial state (its own input gives the fit's prediction).")
      .def("to_dict", [](const Fit& f) { return ToPython(f.json); })
      .def(
          "save", [](const Fit& f, py::handle path) { WriteJsonFile(PathOf(path), f.json); },
          py::arg("path"), "Write fit.json (for pzt simulate/tune --plant)")
      .def("__repr__", [](const Fit& f) {
        return "<pzt.Fit " + f.result.model->Tag() + ": " + f.json.at("parameters").dump() + ">";
      });
  m.def("identify", &RunIdentify, py::arg("logs"),
        "Fit a model to logs as `pzt identify` does. logs: a path, a pzt.Log, a (t_s, u, y)\n"
        "tuple of arrays [s, V, m], or a list of them (fitted together). Options, the\n"
        "program's flags: model, initial_state, input_hold, skip_samples, gaps, gap_factor,\n"
        "free (list), fix / start ({name: value}), bounds ({name: (lo, hi)}), spec (path),\n"
        "loss, loss_scale, screening_starts, always_search, multistart, seed, max_iterations,\n"
        "threads, max_memory ('available' or a size such as '2G': the fit refused before it\n"
        "starts beyond it), validate and validate_periodic (logs as `logs`; periodic: one\n"
        "period of a periodic steady state, to_dict()['validation_periodic']), and\n"
        "read_log's options for the files.");
}

}  // namespace pzt::python
