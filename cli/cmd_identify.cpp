// pzt identify: fit the stage model to voltage/displacement logs (identify/), write the fit,
// validate it on other logs and plot it.

#include <glog/logging.h>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "plot.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/json_io.hpp"
#include "pzt/core/table.hpp"
#include "pzt/identify/fit_json.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/periodic_validation.hpp"
#include "pzt/identify/piezo_stage.hpp"
#include "pzt/identify/plausibility.hpp"

namespace pzt::cli {

namespace {

using namespace pzt::identify;

struct IdentifyArgs {
  std::vector<std::string> logs, validate, validate_periodic;
  LogReadOptions read;
  GapOptions gaps;
  std::string gap_handling = "split";
  std::vector<std::string> free, fix, bounds, start;
  std::string spec_file;
  std::string loss = "none";
  std::string model = kDefaultModel, initial_state = "auto", input_hold = "linear";
  IdentifyOptions options;
  std::string out_json, report_dir;
  std::string max_memory = "available";
};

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

ParameterSpec BuildSpec(const IdentifyArgs& a) {
  ParameterSpec spec(FindModel(a.model));
  if (!a.spec_file.empty()) ApplySpecJson(ReadJsonFile(a.spec_file), a.spec_file, &spec);
  for (const std::string& name : SplitNames(a.free)) spec.Free(name);
  for (const std::string& text : a.fix) ApplyAssignment(text, "--fix", &spec);
  for (const std::string& text : a.start) ApplyAssignment(text, "--start", &spec);
  for (const std::string& text : a.bounds) ApplyAssignment(text, "--bounds", &spec);
  spec.Validate();
  return spec;
}

// Bytes from "2G", "500M", "64k", "1.5GB" or a plain number (powers of 1024).
double ParseBytes(const std::string& text, const std::string& option) {
  size_t used = 0;
  double value = -1.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  std::string unit = text.substr(std::min(used, text.size()));
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  const std::string units = "kKmMgGtT";
  double factor = 1.0;
  if (unit.size() == 1 && units.find(unit[0]) != std::string::npos)
    factor = std::pow(1024.0, 1 + double(units.find(unit[0]) / 2));
  else if (!unit.empty())
    value = -1.0;
  if (!(value > 0) || !std::isfinite(value))
    throw InvalidArgument(option + " '" + text +
                          "': expected a size such as 2G, 500M or 800000000 (bytes), or "
                          "'available'");
  return value * factor;
}

// MemAvailable of /proc/meminfo [bytes]; 0 when unknown.
double AvailableMemory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double kib = 0.0;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return 0.0;
}

std::string Bytes(double bytes) {
  std::ostringstream out;
  out.precision(3);
  if (bytes >= 1024.0 * 1024 * 1024)
    out << bytes / (1024.0 * 1024 * 1024) << " GB";
  else
    out << bytes / (1024.0 * 1024) << " MB";
  return out.str();
}

// Refuses, before the fit, logs whose fit would not fit in --max-memory (or the memory
// available now, which the logs already read do not need again).
void CheckMemory(const IdentifyArgs& a, const std::vector<StageLog>& logs,
                 const std::vector<const std::vector<StageLog>*>& held, const ParameterSpec& spec) {
  const bool available = a.max_memory == "available";
  const double limit =
      available ? AvailableMemory_bytes() : ParseBytes(a.max_memory, "--max-memory");
  if (!(limit > 0)) return;  // unknown: nothing to check against
  const double fit = IdentifyMemory_bytes(logs, spec, a.options);
  size_t samples = 0;
  double read = 0.0;
  for (const StageLog& log : logs) samples += log.size();
  for (const auto* set : held)
    for (const StageLog& log : *set)
      read += double(log.size()) * (3 * sizeof(double) + sizeof(int));
  const double need = available ? fit : fit + read;
  if (need <= limit) return;
  std::ostringstream why;
  why.precision(3);
  why << "the fit of " << samples << " samples would take about " << Bytes(need)
      << (available ? "" : " with the logs read (" + Bytes(read) + ")") << ", more than "
      << (available ? "the " + Bytes(limit) + " of memory available (MemAvailable)"
                    : "--max-memory " + a.max_memory)
      << "; fit a shorter or decimated log, free memory, or raise --max-memory";
  throw InvalidArgument(why.str());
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
  a.options.loss = ParseLossKind(a.loss);
  a.options.initial_state = ParseInitialStateChoice(a.initial_state);
  a.options.model.input_hold = ParseInputHold(a.input_hold);
  a.options.progress_stream = &std::cerr;
  a.options.Validate();
  a.gaps.handling = ParseGapHandling(a.gap_handling);
  a.gaps.min_segment_samples = a.read.min_samples;
  a.gaps.Validate();
  const ParameterSpec spec = BuildSpec(a);
  // Every file is read and checked before the fit, so a bad validation log fails fast.
  std::vector<StageLog> logs, validation;
  for (const std::string& file : a.logs) logs.push_back(ReadStageLog(file, a.read));
  for (const std::string& file : a.validate) validation.push_back(ReadStageLog(file, a.read));
  std::vector<StageLog> periodic_logs;
  for (const std::string& file : a.validate_periodic)
    periodic_logs.push_back(ReadStageLog(file, a.read));
  // Gaps: the fit logs as --gaps says; a prediction from the input alone cannot restart after
  // a gap, so validation logs are only refused or noted.
  // Gaps integrated through are warnings; split ones, notes.
  std::vector<std::string> gap_notes, gap_warnings;
  logs = HandleGaps(std::move(logs), a.gaps,
                    a.gaps.handling == GapHandling::kIgnore ? &gap_warnings : &gap_notes);
  GapOptions through = a.gaps;
  if (through.handling == GapHandling::kSplit) {
    through.handling = GapHandling::kIgnore;
    through.ignored_because =
        "a validation log is predicted from its input alone, so it is not split; --gaps refuse "
        "refuses it";
  }
  for (auto* set : {&validation, &periodic_logs})
    *set = HandleGaps(std::move(*set), through, &gap_warnings);
  for (const auto* set : {&logs, &validation, &periodic_logs}) CheckInputUnits(*spec.model, *set);
  for (const StageLog& log : logs)
    if (a.options.skip_samples >= log.t_s.size())
      throw InvalidArgument("--skip-samples " + std::to_string(a.options.skip_samples) +
                            " is at or beyond the length of " + log.file + " (" +
                            std::to_string(log.t_s.size()) + " samples): nothing is left to fit");
  CheckMemory(a, logs, {&logs, &validation, &periodic_logs}, spec);
  if (!a.report_dir.empty() && !GnuplotAvailable())
    throw InvalidArgument("--report needs gnuplot, which is not installed (gnuplot-nox)");
  if (!a.report_dir.empty()) CreateOutputDirectory(a.report_dir, "--report");

  IdentifyResult result = Identify(logs, spec, a.options);
  const Model& model = *result.model;
  result.linear = FitLinearBaseline(logs, validation);
  const double delay_s = result.logs.front().delay_s;
  std::vector<LogFit> validation_fits;
  std::vector<std::vector<double>> validation_predictions(validation.size());
  for (size_t v = 0; v < validation.size(); ++v) {
    std::string reason;
    const InitialStateKind kind = ChooseInitialState(
        validation[v],
        a.options.initial_state == InitialStateChoice::kEstimate ? InitialStateChoice::kAuto
                                                                 : a.options.initial_state,
        &reason);
    validation_fits.push_back(EvaluateOnLog(model, result.values, validation[v], delay_s, kind,
                                            result.model_options, &validation_predictions[v]));
    validation_fits.back().initial_state_reason = reason;
  }
  std::vector<std::string>& warnings = result.diagnostics.warnings;
  for (const std::string& w : gap_warnings) warnings.push_back(w);
  for (const std::string& w : ValidationWarnings(result, spec, validation_fits))
    warnings.push_back(w);
  if (result.logs.front().rmse_m > result.linear.logs.front().rmse_m)
    warnings.push_back(
        "the fit is worse than the static linear model x = g u + offset (a local minimum); try "
        "--multistart 10");
  for (const std::string& w : ImplausibleUnitWarnings(*result.model, result.values, logs))
    warnings.push_back(w);
  nlohmann::json fit = FitToJson(result, validation_fits, a.options);
  fit["validation_periodic"] = nlohmann::json::array();
  for (const StageLog& log : periodic_logs) {
    const PeriodicLogFit p = EvaluatePeriodicOnLog(model, result.values, log, result.model_options);
    nlohmann::json entry = LogFitToJson(model, p.fit);
    entry["warmup_periods"] = p.warmup_periods;
    entry["period_change_m"] = p.period_change_m;
    entry["periodic_converged"] = p.converged;
    fit["validation_periodic"].push_back(entry);
    if (!p.converged)
      std::cerr << "pzt: warning: " << log.file << ": no periodic steady state after "
                << p.warmup_periods << " warm-up periods (the last two differ by "
                << p.period_change_m << " m RMS); its RMSE includes a transient\n";
  }

  fit["gaps"] = nlohmann::json::array();
  for (const auto* list : {&gap_notes, &gap_warnings})
    for (const std::string& text : *list) fit["gaps"].push_back(text);
  for (const std::string& note : gap_notes) std::cerr << "pzt: note: " << note << "\n";
  if (!result.identifiability_note.empty())
    std::cerr << "pzt: note: " << result.identifiability_note << "\n";
  for (const LogFit& f : result.logs)
    std::cerr << "pzt: note: " << f.file << ": initial state "
              << InitialStateKindName(f.initial_state) << " (" << f.initial_state_reason << ")\n";
  std::cerr
      << "pzt: note: RMSE / noise = " << result.diagnostics.rmse_over_noise << " (noise "
      << result.diagnostics.noise_m
      << " m, white-noise level from the residual's third differences: the top of the band)\n";
  for (const LogFit& f : result.logs)
    std::cerr << "pzt: note: " << f.file << ": noise model " << f.noise_model.Describe(1.0) << "\n";
  for (const std::string& w : warnings) std::cerr << "pzt: warning: " << w << "\n";
  if (!a.report_dir.empty()) {
    for (size_t l = 0; l < logs.size(); ++l) {
      const LogFit& f = result.logs[l];
      std::vector<double> nuisance = {f.offset_m, f.drift_m_per_s, f.delay_s};
      nuisance.insert(nuisance.end(), f.state0.begin(), f.state0.end());
      PlotLog(a.report_dir + "/fit_" + std::to_string(l + 1) + ".png", "fit " + logs[l].file,
              logs[l],
              PredictOutput(model, result.values, logs[l], nuisance, f.initial_state,
                            result.model_options),
              model.InputUnit());
    }
    for (size_t v = 0; v < validation.size(); ++v)
      PlotLog(a.report_dir + "/validation_" + std::to_string(v + 1) + ".png",
              "validation " + validation[v].file, validation[v], validation_predictions[v],
              model.InputUnit());
  }
  if (!a.out_json.empty()) WriteJsonFile(a.out_json, fit);
  std::cout << fit.dump(2) << "\n";
}

}  // namespace

void RegisterIdentify(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* c = app.add_subcommand(
      "identify",
      "Fit a model (default the piezo stage: Bouc-Wen, docs/model.md#the-stage) to logs of applied "
      "voltage "
      "and\n"
      "measured displacement by output-error least squares (Ceres, autodiff through the same\n"
      "kernel simulate runs). Prints the fit as JSON; --out writes it, and\n"
      "'pzt simulate --plant FIT.json' uses it as the plant.\n\n"
      "Identifiability: from voltage and displacement only m/k and b/k are identifiable, so k is\n"
      "fixed (3e5 N/m) unless you fix m or b instead; freeing all three is refused.\n"
      "Free by default: m b d alpha beta gamma, and per log: offset (sensor zero) and h0 (the\n"
      "hysteresis at the first sample). delay (output lag [s]) is fixed at 0 unless --free "
      "delay.\n\n"
      "Example (the PI P-885.91 data shipped in datasets/):\n"
      "  pzt identify datasets/piezo-pi-p885/Model_Vi_Do.dat --input-col 1 --output-col 5\n"
      "      --output-unit um --rate 200\n"
      "      --validate datasets/piezo-pi-p885/Test_Vi_Do_Di.cols1-5.dat\n"
      "      --out fit.json --report report/");
  c->add_option("logs", args->logs, "Logs to fit together (shared physical parameters)")
      ->required();
  c->add_option("--model", args->model, "Model to fit: " + ModelTags())->capture_default_str();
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
  c->add_option("--skip-samples", args->options.skip_samples,
                "Simulate but do not fit the first N samples of every log (a transient)")
      ->capture_default_str();
  c->add_option("--gaps", args->gap_handling,
                "Time steps above --gap-factor times the median (lost rows, a paused\n"
                "recording): split (fit the segments between gaps as separate logs sharing the\n"
                "parameters, each after a gap with its own estimated initial state; segments\n"
                "shorter than 20 samples are left out), refuse (exit 2 naming the file and\n"
                "line), or ignore (integrate through, the input interpolated across the gap).\n"
                "Validation logs are never split: split notes their gaps. fit.json \"gaps\"\n"
                "says what was found and done")
      ->capture_default_str();
  c->add_option("--gap-factor", args->gaps.gap_factor,
                "A time step above this many times the log's median step is a gap (5: up to\n"
                "four consecutive dropped rows are integrated through)")
      ->capture_default_str();
  c->add_option("--time-col", args->read.time_column,
                "Time column, header name or 1-based index (default: t_s, time, ...)");
  c->add_option("--input-col", args->read.input_column,
                "Voltage column (default: voltage_V, u_V, u, input, ...)");
  c->add_option("--output-col", args->read.output_column,
                "Displacement column (default: displacement_m, x_m, y, position, ...)");
  c->add_option("--rate", args->read.rate_Hz, "Sample rate [Hz] of logs without a time column");
  c->add_option("--time-unit", args->read.time_unit,
                "s, ms or us (default: header suffix, else s)");
  c->add_option("--input-unit", args->read.input_unit,
                "V, mV or kV (a voltage: piezo-stage) or N, mN or kN (a force:\n"
                "bouc-wen-oscillator); default: the header suffix (u_V, u_N), else the model's;\n"
                "a log of the other quantity than the model's input is refused");
  c->add_option("--output-unit", args->read.output_unit,
                "m, mm, um or nm (default: header suffix, else m)");
  c->add_option("--free", args->free,
                "Free these parameters (comma-separated, repeatable): m b k d alpha beta gamma\n"
                "n (the Bouc-Wen exponent, fixed at 1 by default; bounded to [1, 4], slower to\n"
                "fit) offset drift delay x0 v0 h0")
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
  c->add_option("--loss-scale", args->options.loss_scale_m,
                "Residual [m] beyond which the robust loss down-weights a sample")
      ->capture_default_str();
  c->add_option("--screening-starts", args->options.screening_starts,
                "Global search: this many seeded random starts besides the default one are\n"
                "screened by a short fit on a decimated copy of the logs (under every initial\n"
                "state --initial-state auto considers); the best two (and a window's default\n"
                "start) get the full fit besides the default start's. It is skipped when the\n"
                "default start's fit leaves a residual like white noise (fit.json\n"
                "search_skipped; docs/identify.md). 0: the default start only")
      ->capture_default_str();
  c->add_flag("--always-search", args->options.always_search,
              "Run the global search even when the default start's fit leaves a residual like\n"
              "white noise (the search then cannot do better than chance, but a local minimum\n"
              "within 1.5 % of the noise's RMSE on 10,000 samples, 3.5 % on 2,000, would pass\n"
              "the test)");
  c->add_option("--multistart", args->options.multistart,
                "Extra full fits from random starts around the default start (after the\n"
                "screened ones); the best fit wins. For hard cases; the screening is cheaper")
      ->capture_default_str();
  c->add_option("--seed", args->options.seed,
                "Seed of the screening and multi-start draws (same seed, same fit)")
      ->capture_default_str();
  c->add_option("--max-iterations", args->options.max_iterations, "Iterations per start")
      ->capture_default_str();
  c->add_option("--threads", args->options.threads, "Ceres threads")->capture_default_str();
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
