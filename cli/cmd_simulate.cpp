// pzt simulate: one run of the stage loop; CSV trace and a JSON summary.

#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "loop_options.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/step_metrics.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/io/table.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"
#include "simulate_oscillator.hpp"
#include "tune_options.hpp"

namespace pzt::cli {

namespace {

struct SimulateArgs {
  LoopArgs loop;
  std::string signal = "step:amplitude=80";
  double t_end_s = 1.0;
  double sample_interval_s = 1e-5;
  std::string out_csv, json_file;
  std::string index_unit = "V";
  double itse_weight = 1.0, iae_weight = 1.0;
  double rise_low = 0.1, rise_high = 0.9, settling_band = 0.02;
  // 5e6 samples: ~280 MB of trace in memory and ~0.6 GB of CSV; beyond that a typo such as
  // --sample-interval 1e-9 would fill the disk before the run ends.
  double max_samples = 5e6;
  OscillatorSimulateArgs oscillator;
};

// The trace holds t_end / interval + 1 samples (plus breakpoints); refuse before running.
void RequireTraceSize(const SimulateArgs& a) {
  const double samples = a.t_end_s / a.sample_interval_s + 1.0;
  if (samples <= a.max_samples) return;
  std::ostringstream m;
  m << "--t-end " << a.t_end_s << " s at --sample-interval " << a.sample_interval_s << " s records "
    << samples << " samples, more than --max-samples " << a.max_samples
    << " (each ~56 bytes in memory, ~120 of CSV): raise the interval, shorten the run, or "
       "raise --max-samples";
  throw InvalidArgument(m.str());
}

void Run(const SimulateArgs& a, CLI::App* command);

// The stage loop's options mean nothing to the oscillator: refused with it.
void RunModel(const SimulateArgs& a, CLI::App* command) {
  // --model names the stage's observer-model file, or the other model to simulate.
  if (a.loop.model_file != kOscillatorModelTag) return Run(a, command);
  for (const CLI::Option* option : command->get_options()) {
    const std::string name = option->get_name();
    const bool shared = name == "--plant" || name == "--signal" || name == "--t-end" ||
                        name == "--sample-interval" || name == "--out" || name == "--json" ||
                        name == "--force" || name == "--model" || name == "--max-samples" ||
                        name == "--help";
    if (option->count() > 0 && !shared && option->get_description().rfind("bouc-wen", 0) != 0)
      throw InvalidArgument(name + " applies to --model piezo-stage only");
  }
  SharedSimulateArgs shared{
      a.loop.plant_file, a.signal,           a.out_csv, a.json_file, command->count("--signal") > 0,
      a.t_end_s,         a.sample_interval_s};
  RunOscillatorSimulation(a.oscillator, shared);
}

void Run(const SimulateArgs& a, CLI::App* command) {
  LoopSpec<double> spec = BuildLoopSpec(a.loop, command);
  spec.reference = ParseSignalSpec(a.signal);
  spec = PrepareLoopSpec(spec);
  SimulationOptions sim;
  sim.t_end_s = a.t_end_s;
  sim.output.interval_s = a.sample_interval_s;
  sim.integrator = BuildIntegrator(a.loop);
  sim.Validate();
  RequireTraceSize(a);
  const ErrorUnit unit = ParseErrorUnit(a.index_unit);
  CompositeWeights weights{a.itse_weight, a.iae_weight};
  weights.Validate();
  StepInfoOptions step_options;
  step_options.rise_low = a.rise_low;
  step_options.rise_high = a.rise_high;
  step_options.settling_band = a.settling_band;
  step_options.Validate();

  Trace trace;
  const SimulationResult result = SimulateTrace(spec, sim, &trace);
  const double d = spec.model.d_m_per_V;

  nlohmann::json summary;
  summary["mode"] = LoopModeName(spec.controller.mode);
  summary["signal"] = spec.reference->ToJson();
  summary["t_end_s"] = a.t_end_s;
  summary["plant"] = StageToJson(spec.plant);
  summary["gains"] = GainsToJson(spec.gains);
  summary["controller"] = ControllerToJson(spec.controller);
  summary["index_error_unit"] = ErrorUnitName(unit);
  summary["indices"] = IndicesToJson(result.indices.Scaled(ErrorUnitFactor(unit, d)), weights);
  std::vector<double> error_um(trace.size());
  for (size_t i = 0; i < trace.size(); ++i) error_um[i] = trace.e_V[i] * d * 1e6;
  const ErrorStats stats = ComputeErrorStats(trace.t_s, error_um, 0.0, trace.t_s.back());
  summary["tracking_error_um"] = {{"min", stats.min}, {"max", stats.max}, {"rms", stats.rms}};
  if (spec.reference->ToJson().at("kind") == "step" && result.ok()) {
    const double final_V = spec.reference->Value(a.t_end_s);
    try {
      StepInfo info = ComputeStepInfo(trace.t_s, trace.x_m, step_options, d * final_V);
      nlohmann::json s = StepInfoToJson(info);
      s["steady_state_error_nm"] = info.steady_state_error * 1e9;
      s["unit_of_values"] = "m";
      summary["step_metrics"] = s;
    } catch (const InvalidArgument& e) {
      summary["step_metrics"] = nullptr;
      std::cerr << "pzt: warning: no step metrics: " << e.what() << "\n";
    }
  }
  summary["integration"] = IntegrationToJson(result.stats);
  if (result.ok() && trace.size() > 0) {
    // The loop linearised where the run ends (docs/tune.md#stability-margins).
    std::vector<tune::LoopMargins> branches;
    const tune::LoopMargins worst =
        tune::MarginsAt(spec, {trace.h_m.back(), trace.hhat_m.back(), trace.u_V.back()}, &branches);
    summary["margins"] = MarginsJson(worst, branches);
  }

  // Both outputs or neither: a failed --json must not leave a trace behind.
  std::vector<std::pair<std::string, std::string>> outputs;
  if (!a.out_csv.empty()) {
    outputs.emplace_back(a.out_csv,
                         CsvText({"t_s", "u_ref_V", "u_V", "x_m", "h_m", "hhat_m", "e_V"},
                                 {&trace.t_s, &trace.u_ref_V, &trace.u_V, &trace.x_m, &trace.h_m,
                                  &trace.hhat_m, &trace.e_V}));
    summary["trace"] = a.out_csv;
  }
  if (!a.json_file.empty()) outputs.emplace_back(a.json_file, summary.dump(2) + "\n");
  WriteFilesAtomically(outputs);
  std::cout << summary.dump(2) << "\n";
  if (!result.ok()) {
    std::ostringstream m;
    m << "the simulation stopped early (" << IntegrationStatusName(result.stats.status)
      << " at t = " << result.stats.t_end_s << " s); the summary shows the run up to there";
    throw UnusableResult(m.str());
  }
}

}  // namespace

void RegisterSimulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand("simulate", CommandHelp("simulate"));
  AddLoopOptions(c, &args->loop);
  c->get_option("--model")->description(
      "bouc-wen-oscillator: simulate that model instead of the stage; otherwise a JSON file "
      "of the parameters the observer and feedforward assume (default: the plant's)");
  AddOscillatorSimulateOptions(c, &args->oscillator);
  c->add_option("--signal", args->signal,
                "Reference voltage, kind:key=value,...\n" + SignalSpecHelp())
      ->capture_default_str();
  c->add_option("--t-end", args->t_end_s, "Horizon [s]")->capture_default_str();
  c->add_option("--sample-interval", args->sample_interval_s, "Trace sample interval [s]")
      ->capture_default_str();
  c->add_option("--max-samples", args->max_samples,
                "Refuse runs whose trace would hold more samples (t_end / interval + 1)")
      ->capture_default_str();
  c->add_option("--out", args->out_csv, "Write the trace to this CSV file");
  c->add_option("--json", args->json_file, "Also write the summary to this JSON file");
  c->add_option("--index-unit", args->index_unit, "Unit of e in the indices: V, m or um")
      ->capture_default_str();
  c->add_option("--itse-weight", args->itse_weight, "Weight of ITSE in ITSE+AE")
      ->capture_default_str();
  c->add_option("--iae-weight", args->iae_weight, "Weight of IAE in ITSE+AE")
      ->capture_default_str();
  c->add_option("--rise-low", args->rise_low, "Rise time from this fraction of the step")
      ->capture_default_str();
  c->add_option("--rise-high", args->rise_high, "... to this fraction")->capture_default_str();
  c->add_option("--settling-band", args->settling_band, "Settling band, fraction of the step")
      ->capture_default_str();
  SetAction(c, [args, c] { RunModel(*args, c); });
}

}  // namespace pzt::cli
