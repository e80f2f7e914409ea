// pzt identify: fit the stage model to voltage/displacement logs (identify/), write the fit,
// validate it on other logs and plot it.

#include <glog/logging.h>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "log_read_options.hpp"
#include "model_selection_report.hpp"
#include "plot.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/model_selection.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/workflow.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/memory_limit.hpp"
#include "pzt/io/table.hpp"

namespace pzt::cli {

namespace {

using namespace pzt::identify;

struct IdentifyArgs {
  std::vector<std::string> logs, validate, validate_periodic;
  LogReadArgs log;
  std::vector<std::string> free, fix, bounds, start;
  std::string spec_file;
  std::string loss = "none";
  std::string model = kDefaultModel, initial_state = "auto", input_hold = "linear";  // or auto
  IdentifyWorkflowOptions options;
  std::string out_json, report_dir;
  std::string max_memory = "available";
  std::string sensor_noise;  // RMS[:BANDWIDTH_HZ]
};

// --sensor-noise RMS or RMS:BANDWIDTH_HZ into the fit's options.
void ParseSensorNoise(const std::string& text, IdentifyOptions* options) {
  if (text.empty()) return;
  const size_t colon = text.find(':');
  double rms = NAN, band = 0.0;
  try {
    size_t used = 0;
    rms = std::stod(text.substr(0, colon), &used);
    if (used != text.substr(0, colon).size()) rms = NAN;
    if (colon != std::string::npos) {
      band = std::stod(text.substr(colon + 1), &used);
      if (used != text.size() - colon - 1) band = NAN;
    }
  } catch (const std::exception&) {
    rms = NAN;
  }
  if (!(rms > 0 && std::isfinite(rms)) || !(band >= 0 && std::isfinite(band)))
    throw InvalidArgument("--sensor-noise '" + text +
                          "': expected RMS [m] > 0, or RMS:BANDWIDTH_HZ (e.g. 1e-8 or 1e-8:1000)");
  options->sensor_noise_m = rms;
  options->sensor_noise_bandwidth_Hz = band;
}

std::vector<std::string> SplitNames(const std::vector<std::string>& items) {
  std::vector<std::string> names;
  for (const std::string& item : items) {
    std::stringstream in(item);
    std::string name;
    while (std::getline(in, name, ','))
      if (!name.empty()) names.push_back(name);
  }
  return names;
}

ParameterSpec BuildSpec(const IdentifyArgs& a, const ModelCandidate& family) {
  ParameterSpec spec(FindModel(family.model));
  if (!a.spec_file.empty()) ApplySpecJson(ReadJsonFile(a.spec_file), a.spec_file, &spec);
  for (const std::string& name : family.free) spec.Free(name);
  for (const std::string& name : SplitNames(a.free)) spec.Free(name);
  for (const std::string& text : a.fix) ApplyAssignment(text, "--fix", &spec);
  for (const std::string& text : a.start) ApplyAssignment(text, "--start", &spec);
  for (const std::string& text : a.bounds) ApplyAssignment(text, "--bounds", &spec);
  spec.Validate();
  return spec;
}

// Whether --fix or the --spec file fixes the delay (to 0 too: then it is not searched).
bool UserFixesDelay(const IdentifyArgs& a) {
  for (const std::string& text : a.fix)
    if (text.rfind("delay=", 0) == 0) return true;
  if (a.spec_file.empty()) return false;
  const nlohmann::json spec = ReadJsonFile(a.spec_file);
  return spec.contains("fix") && spec["fix"].is_object() && spec["fix"].contains("delay");
}

// Refuses, before the fit, logs whose fit would not fit in --max-memory (or the memory
// available now, which the logs already read do not need again).
void CheckMemory(const IdentifyArgs& a, const std::vector<StageLog>& logs,
                 const std::vector<const std::vector<StageLog>*>& held, const ParameterSpec& spec) {
  size_t samples = 0;
  double read = 0.0;
  for (const StageLog& log : logs) samples += log.size();
  for (const auto* set : held)
    for (const StageLog& log : *set)
      read += double(log.size()) * (3 * sizeof(double) + sizeof(int));
  CheckMemoryLimit(a.max_memory, "--max-memory",
                   "the fit of " + std::to_string(samples) + " samples",
                   IdentifyMemory_bytes(logs, spec, a.options.fit), read,
                   "fit a shorter or decimated log, free memory, or raise --max-memory");
}

// Measured against simulated, the residual, and the measured loop against the model's.
void PlotLog(const std::string& path, const std::string& title, const StageLog& log,
             const std::vector<double>& prediction_m, const std::string& input_unit) {
  auto um = [](const std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = v[i] * 1e6;
    return out;
  };
  std::vector<double> residual(log.size());
  for (size_t i = 0; i < log.size(); ++i) residual[i] = log.y_m[i] - prediction_m[i];
  const std::vector<double> y = um(log.y_m), yhat = um(prediction_m);
  Panel response{title + ": measured and simulated",
                 "t [s]",
                 "x [um]",
                 {{"measured", log.t_s, y}, {"model", log.t_s, yhat}}};
  Panel error{
      "residual (measured - model)", "t [s]", "[um]", {{"residual", log.t_s, um(residual)}}};
  Panel loop{"hysteresis loop",
             "u [" + input_unit + "]",
             "x [um]",
             {{"measured", log.u_V, y}, {"model", log.u_V, yhat}}};
  WritePng(path, {response, error, loop});
}

void Run(IdentifyArgs a) {
  // Ceres logs a rank-deficient covariance through glog as an error; the fit reports it in its
  // own words (rank_deficient, uncertainty_note), so glog stays quiet below fatal.
  FLAGS_minloglevel = google::GLOG_FATAL;
  IdentifyWorkflowOptions& options = a.options;
  options.fit.loss = ParseLossKind(a.loss);
  options.fit.initial_state = ParseInitialStateChoice(a.initial_state);
  options.fit.model.input_hold = ParseInputHold(a.input_hold);
  options.fit.progress_stream = &std::cerr;
  ParseSensorNoise(a.sensor_noise, &options.fit);
  options.fit.Validate();
  options.gaps = a.log.Gaps();
  // --model auto: the families compared on the fit logs (SelectModel), the chosen one fitted.
  const bool automatic = a.model == "auto";
  ModelCandidate family = automatic ? AutoCandidates().front() : FindCandidate(a.model);
  ParameterSpec spec = automatic ? ParameterSpec(FindModel(family.model)) : BuildSpec(a, family);
  if (UserFixesDelay(a)) options.fit.delay_search_samples = 0;  // a delay known, even 0
  // Every file is read and checked before the fit, so a bad validation log fails fast.
  IdentifyLogs read;
  for (const auto& [files, logs] : {std::pair{&a.logs, &read.fit},
                                    {&a.validate, &read.validation},
                                    {&a.validate_periodic, &read.periodic}})
    for (const std::string& file : *files) logs->push_back(ReadStageLog(file, a.log.read));
  const PreparedIdentifyLogs prepared = PrepareIdentifyLogs(std::move(read), *spec.model, options);
  const IdentifyLogs& logs = prepared.logs;
  CheckMemory(a, logs.fit, {&logs.fit, &logs.validation, &logs.periodic}, spec);
  if (!a.report_dir.empty() && !GnuplotAvailable())
    throw InvalidArgument("--report needs gnuplot, which is not installed (gnuplot-nox)");
  if (!a.report_dir.empty()) CreateOutputDirectory(a.report_dir, "--report");
  std::unique_ptr<ModelSelection> selection;
  if (automatic) {
    selection = std::make_unique<ModelSelection>(SelectModel(
        logs.fit, [&](const ModelCandidate& c) { return BuildSpec(a, c); }, options.fit));
    family = selection->table[selection->chosen].candidate;
    spec = BuildSpec(a, family);
    std::cerr << "pzt: note: --model auto: " << selection->reason << "\n";
  }

  IdentifyWorkflowResult result = RunIdentifyWorkflow(prepared, spec, options);
  if (selection) result.fit_json["model_selection"] = selection->ToJson();
  for (const IdentifyMessage& m : result.summary.messages)
    std::cerr << (m.kind == IdentifyMessage::Kind::kNote ? "pzt: note: " : "pzt: warning: ")
              << m.text << "\n";
  if (!a.report_dir.empty()) {
    const std::string unit = result.fit.model->InputUnit();
    for (size_t l = 0; l < logs.fit.size(); ++l)
      PlotLog(a.report_dir + "/fit_" + std::to_string(l + 1) + ".png", "fit " + logs.fit[l].file,
              logs.fit[l], FitLogPrediction_m(result.fit, logs.fit[l], l), unit);
    for (size_t v = 0; v < logs.validation.size(); ++v)
      PlotLog(a.report_dir + "/validation_" + std::to_string(v + 1) + ".png",
              "validation " + logs.validation[v].file, logs.validation[v],
              result.validation_predictions_m[v], unit);
    if (selection) WriteModelSelectionReport(a.report_dir, *selection, logs);
  }
  if (!a.out_json.empty()) WriteJsonFile(a.out_json, result.fit_json);
  std::cout << result.fit_json.dump(2) << "\n";
}

}  // namespace

void RegisterIdentify(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* c = app.add_subcommand("identify", CommandHelp("identify"));
  c->add_option("logs", args->logs, "Logs to fit together (shared physical parameters)")
      ->required();
  c->add_option("--model", args->model,
                "Model to fit: " + ModelTags() + ",\na family of --list-models (" +
                    AutoCandidateNames() +
                    "), or auto: the families compared by block cross-validation on the\n"
                    "fit logs alone (never --validate), the one picked fitted (fit.json\n"
                    "model_selection; docs/identify.md, \"Choosing the family\")")
      ->capture_default_str();
  c->add_flag_callback(
       "--list-models",
       [] {
         std::cout << ModelListing() << CandidateListing();
         throw CLI::Success();
       },
       "List the models --model takes (tag, parameter count, description; docs/model.md) and exit")
      ->trigger_on_parse();
  c->add_option("--initial-state", args->initial_state,
                "State at each log's first sample: auto (chosen per log from the data; the fit\n"
                "says which and why), rest (at rest in equilibrium with the first sample; h0\n"
                "fitted), zero-history (at rest at 0 V with no hysteresis before the log, the\n"
                "input jumping to its first value: logs recorded from a stage switched on at\n"
                "the first sample), estimate (x0, v0, h0 fitted: a window cut from a longer run)")
      ->capture_default_str();
  c->add_option("--input-hold", args->input_hold,
                "Input between samples: linear (a smooth input sampled fast enough) or zoh (a\n"
                "DAC holding each sample until the next)")
      ->capture_default_str();
  c->add_option("--skip-samples", args->options.fit.skip_samples,
                "Simulate but do not fit the first N samples of every log (a transient)")
      ->capture_default_str();
  AddLogReadOptions(c, &args->log);
  c->add_option("--free", args->free,
                "Free these parameters (comma-separated, repeatable), by model:\n" +
                    ParameterNamesHelp() + "and offset, drift, delay")
      ->allow_extra_args(false);
  c->add_option("--fix", args->fix, "Fix a parameter, name=value in SI units (repeatable)")
      ->allow_extra_args(false);
  c->add_option("--start", args->start, "Start value of a free parameter, name=value (repeatable)")
      ->allow_extra_args(false);
  c->add_option("--bounds", args->bounds,
                "Bounds name=lo:hi, either side may be empty (repeatable)")
      ->allow_extra_args(false);
  c->add_option("--spec", args->spec_file,
                "JSON spec {\"free\": [..], \"fix\": {..}, \"start\": {..}, \"bounds\": "
                "{name: [lo, hi]}}, applied before the options above");
  c->add_option("--loss", args->loss,
                "Robust loss per sample: " + JoinNames(identify::kLossKindNames, ", ", " or "))
      ->capture_default_str();
  c->add_option("--loss-scale", args->options.fit.loss_scale_m,
                "Residual [m] beyond which the robust loss down-weights a sample")
      ->capture_default_str();
  c->add_option("--screening-starts", args->options.fit.screening_starts,
                "Global search: this many seeded random starts besides the default one are\n"
                "screened by a short fit on a decimated copy of the logs (under every initial\n"
                "state --initial-state auto considers); the best two (and a window's default\n"
                "start) get the full fit besides the default start's. It is skipped when the\n"
                "default start's fit leaves a residual like white noise (fit.json\n"
                "search_skipped; docs/identify.md). 0: the default start only")
      ->capture_default_str();
  c->add_flag("--always-search", args->options.fit.always_search,
              "Run the global search even when the default start's fit leaves a residual like\n"
              "white noise (the search then cannot do better than chance, but a local minimum\n"
              "within 1.5 % of the noise's RMSE on 10,000 samples, 3.5 % on 2,000, would pass\n"
              "the test)");
  c->add_option("--multistart", args->options.fit.multistart,
                "Extra full fits from random starts around the default start (after the\n"
                "screened ones); the best fit wins. For hard cases; the screening is cheaper")
      ->capture_default_str();
  c->add_option("--seed", args->options.fit.seed,
                "Seed of the screening and multi-start draws (same seed, same fit)")
      ->capture_default_str();
  c->add_option("--max-iterations", args->options.fit.max_iterations, "Iterations per start")
      ->capture_default_str();
  c->add_option("--threads", args->options.fit.threads, "Ceres threads")->capture_default_str();
  c->add_option("--delay-search", args->options.fit.delay_search_samples,
                "When the delay is neither fixed (--fix delay=...) nor free (--free delay) and\n"
                "the residual has delay-like structure, profile the output delay over 0..N\n"
                "sample intervals and fit it free where the least cost is not at 0 (fit.json\n"
                "delay_search; docs/identify.md, \"Delay\"). 0: the delay stays 0")
      ->capture_default_str();
  c->add_option("--sensor-noise", args->sensor_noise,
                "The sensor's noise as you know it, RMS [m] or RMS:BANDWIDTH_HZ (the RMS over\n"
                "0..BANDWIDTH; default the whole band): checked against the residual's noise\n"
                "model over that band. A residual well above it is model error (a warning, no\n"
                "intervals); well below it, the number does not describe the log (a warning).\n"
                "Without it, a periodic input gives the period-to-period noise instead\n"
                "(fit.json logs[].independent_noise; docs/identify.md, \"Noise model\")");
  c->add_flag("--fit-lines", args->options.fit.fit_lines,
              "Fit the residual's spectral lines (mains hum; not a periodic input's harmonics\n"
              "unless at 50 or 60 Hz multiples) as nuisance sinusoids, an amplitude and a phase\n"
              "per line and log, alternating with the model's fit until they settle (fit.json\n"
              "logs[].fitted_lines, with the amplitudes' intervals; docs/identify.md,\n"
              "\"Spectral lines\"). Off by default");
  c->add_option("--validate", args->validate,
                "Simulate the fitted model on this log from its input alone (repeatable); its "
                "offset is fitted, h0 = 0")
      ->allow_extra_args(false);
  c->add_option("--validate-periodic", args->validate_periodic,
                "Logs holding one period of a periodic steady state (e.g. the Bouc-Wen "
                "benchmark's multisine test), predicted as that steady state: the input repeated, "
                "warm-up periods from rest until two periods agree; fit.json "
                "\"validation_periodic\"");
  c->add_option("--max-memory", args->max_memory,
                "Refuse, before the fit, logs whose fit would take more memory than this (2G,\n"
                "500M, bytes) with the logs read, or 'available': more than the memory\n"
                "available now (MemAvailable). Measured: ~2.2 KB per sample, most of it the final\n"
                "residual check's per-sample Jacobian (docs/identify.md, \"Long logs\"); the\n"
                "estimate allows ~2.5 KB, more with --free delay or a robust --loss")
      ->capture_default_str();
  c->add_option("--out", args->out_json, "Write the fit to this JSON file");
  c->add_option("--report", args->report_dir,
                "Write PNG plots (measured vs model, residual, loops) to this directory");
  // Repeatable options take one value per occurrence, so they never swallow the log names.
  SetAction(c, [args] { Run(*args); });
}

}  // namespace pzt::cli
