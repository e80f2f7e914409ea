#include "simulate_oscillator.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/core/periodic.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/io/table.hpp"
#include "pzt/models/band_limited_input.hpp"
#include "pzt/models/bouc_wen_oscillator.hpp"
#include "pzt/models/decimation_filter.hpp"

namespace pzt::cli {

namespace {

struct ForceSamples {
  double t0_s = 0.0, interval_s = 0.0;
  std::vector<double> u_N;
  nlohmann::json description;
};

ForceSamples ReadForceLog(const OscillatorSimulateArgs& a) {
  const Table table = ReadTable(a.input_log);
  const std::vector<double> t = TimeColumn_s(table, FindColumn(table, a.time_col));
  ForceSamples f;
  f.u_N = table.columns[FindColumn(table, a.input_col)];
  if (t.size() < 2) throw InputError(a.input_log, 0, a.time_col, "needs at least 2 samples");
  const size_t bad = BandLimitedInput::FirstNonUniformSample(t);
  if (bad < t.size())
    throw InputError(a.input_log, table.line_of_row[bad], a.time_col,
                     "samples are not uniformly spaced (the force is reconstructed as a "
                     "band-limited signal, which needs a constant sample rate)");
  f.t0_s = t.front();
  f.interval_s = (t.back() - t.front()) / double(t.size() - 1);
  if (!(f.interval_s > 0)) throw InputError(a.input_log, 0, a.time_col, "is not increasing");
  f.description = {{"file", a.input_log}, {"time_col", a.time_col}, {"input_col", a.input_col}};
  return f;
}

ForceSamples SampleSignal(const SharedSimulateArgs& s) {
  if (!(s.sample_interval_s > 0) || !(s.t_end_s > s.sample_interval_s))
    throw InvalidArgument("--t-end must exceed --sample-interval > 0");
  const SignalPtr signal = ParseSignalSpec(s.signal);
  ForceSamples f;
  f.interval_s = s.sample_interval_s;
  const size_t n = static_cast<size_t>(std::floor(s.t_end_s / s.sample_interval_s + 1e-9)) + 1;
  f.u_N.resize(n);
  for (size_t i = 0; i < n; ++i) f.u_N[i] = signal->Value(double(i) * s.sample_interval_s);
  f.description = {{"signal", signal->ToJson()}, {"unit", "N"}};
  return f;
}

double Rms(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v * v;
  return std::sqrt(sum / double(x.size()));
}

}  // namespace

void AddOscillatorSimulateOptions(CLI::App* c, OscillatorSimulateArgs* a) {
  c->add_option("--input-log", a->input_log,
                "bouc-wen-oscillator: force log (uniformly sampled); default: --signal in N");
  c->add_option("--time-col", a->time_col, "bouc-wen-oscillator: time column of --input-log [s]")
      ->capture_default_str();
  c->add_option("--input-col", a->input_col, "bouc-wen-oscillator: force column [N]")
      ->capture_default_str();
  c->add_flag("--periodic", a->periodic,
              "bouc-wen-oscillator: the input is one period of a periodic force; output the "
              "periodic steady state (warm-up periods until two periods agree to 1e-5 of the RMS)");
  c->add_option("--output-filter", a->output_filter,
                "bouc-wen-oscillator: filter the output as the acquisition did: none or "
                "benchmark-decimation (the Noel-Schoukens simulator's 2-2-5 FIR decimation)")
      ->capture_default_str();
  c->add_option("--oscillator-tolerance", a->tolerance,
                "bouc-wen-oscillator: Dormand-Prince relative and absolute tolerance")
      ->capture_default_str();
}

void RunOscillatorSimulation(const OscillatorSimulateArgs& a, const SharedSimulateArgs& s) {
  if (!a.input_log.empty() && s.signal_given)
    throw InvalidArgument("give --input-log or --signal, not both");
  if (a.input_log.empty() && !s.signal_given)
    throw InvalidArgument(
        "--model bouc-wen-oscillator needs a force: --input-log FILE or --signal (in N), e.g. "
        "--signal multisine:...");
  const ZeroPhaseFir filter = OutputFilterByName(a.output_filter);
  const OscillatorParams params =
      s.plant_file.empty() ? OscillatorParams{}
                           : OscillatorFromJson(ReadJsonFile(s.plant_file), s.plant_file);
  OscillatorSimulationOptions options;
  options.integrator.relative_tolerance = options.integrator.absolute_tolerance = a.tolerance;
  options.Validate();
  const ForceSamples force = a.input_log.empty() ? SampleSignal(s) : ReadForceLog(a);
  const BandLimitedInput input(
      force.t0_s, force.interval_s, force.u_N,
      a.periodic ? BandLimitedInput::Extension::kPeriodic : BandLimitedInput::Extension::kHold);
  const size_t n = force.u_N.size();
  std::vector<double> y, v, z;
  IntegrationStats stats;
  auto simulate = [&](size_t samples) {
    y.assign(samples, 0.0);
    v.assign(samples, 0.0);
    z.assign(samples, 0.0);
    stats = SimulateOscillator(params, input, samples, options, {},
                               [&](size_t i, double yi, double vi, double zi) {
                                 y[i] = yi;
                                 v[i] = vi;
                                 z[i] = zi;
                               });
    return stats.status == IntegrationStatus::kSuccess;
  };
  nlohmann::json summary;
  summary["model"] = kOscillatorModelTag;
  summary["parameters"] = OscillatorToJson(params);
  summary["input"] = force.description;
  summary["samples"] = n;
  summary["sample_interval_s"] = force.interval_s;
  bool ok = true;
  if (a.periodic) {
    const PeriodicOptions periodic{};  // two periods agree to 1e-5 of the RMS
    const auto prediction =
        PredictPeriodic<double>(n, periodic, [&](size_t samples, std::vector<double>& out) {
          const bool run_ok = simulate(samples);
          out = y;
          return run_ok;
        });
    ok = prediction.simulated;
    if (ok) {
      // Keep the last period of every trace.
      for (auto* trace : {&y, &v, &z}) trace->erase(trace->begin(), trace->end() - long(n));
    }
    summary["periodic"] = {{"warmup_periods", prediction.warmup_periods},
                           {"period_change_m", prediction.period_change},
                           {"converged", prediction.converged}};
    if (ok && !prediction.converged)
      std::cerr << "pzt: warning: no periodic steady state after " << prediction.warmup_periods
                << " warm-up periods (the last two differ by " << prediction.period_change
                << " m RMS)\n";
  } else {
    ok = simulate(n);
  }
  summary["integration"] = IntegrationToJson(stats);
  summary["output_filter"] = a.output_filter;
  if (ok) {
    std::vector<double> y_out = y;
    if (!filter.taps().empty()) filter.Apply(y, a.periodic, &y_out);
    summary["y_m"] = {{"rms", Rms(y_out)},
                      {"min", *std::min_element(y_out.begin(), y_out.end())},
                      {"max", *std::max_element(y_out.begin(), y_out.end())}};
    if (!s.out_csv.empty()) {
      std::vector<double> t(n);
      for (size_t i = 0; i < n; ++i) t[i] = force.t0_s + double(i) * force.interval_s;
      WriteCsvAtomically(s.out_csv, {"t_s", "u_N", "y_m", "v_m_per_s", "z_N"},
                         {&t, &force.u_N, &y_out, &v, &z});
      summary["trace"] = s.out_csv;
    }
  }
  if (!s.json_file.empty()) WriteJsonFile(s.json_file, summary);
  std::cout << summary.dump(2) << "\n";
  if (!ok)
    throw UnusableResult("the simulation stopped early (" + IntegrationStatusName(stats.status) +
                         " at t = " + std::to_string(stats.t_end_s) + " s)");
}

}  // namespace pzt::cli
