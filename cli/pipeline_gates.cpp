#include "pipeline_gates.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pzt/core/hysteresis.hpp"
#include "pzt/core/signals.hpp"
#include "pzt/core/stage_hysteresis.hpp"
#include "pzt/identify/plausibility.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/signal_spec.hpp"
#include "pzt/tune/gains_file.hpp"
#include "tune_options.hpp"
#include "tune_target.hpp"

namespace pzt::cli {

namespace {

std::string Fmt(double v, const char* f = "%.3g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::vector<identify::StageLog> ReadLogs(const PipelineOptions& a) {
  const identify::LogReadOptions o = LogReadOptionsOf(a);
  std::vector<identify::StageLog> logs;
  for (const std::string& file : a.logs) logs.push_back(identify::ReadStageLog(file, o));
  return logs;
}

// The frequency below which `fraction` of the detrended signal's power lies [rad/s].
double PowerBand(const std::vector<double>& u, double dt, double fraction) {
  const size_t n = u.size();
  if (n < 8) return 0.0;
  // Mean and linear trend removed: a ramp's power would sit at the lowest bins anyway.
  double st = 0, su = 0, stt = 0, stu = 0;
  for (size_t i = 0; i < n; ++i) st += i, su += u[i], stt += double(i) * i, stu += i * u[i];
  const double slope = (n * stu - st * su) / (n * stt - st * st);
  const double offset = (su - slope * st) / n;
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = u[i] - offset - slope * i;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, x);
  std::vector<double> power(n / 2 + 1);
  double total = 0;
  for (size_t k = 1; k < power.size(); ++k) total += power[k] = std::norm(spectrum[k]);
  if (!(total > 0)) return 0.0;
  double sum = 0;
  for (size_t k = 1; k < power.size(); ++k)
    if ((sum += power[k]) >= fraction * total) return 2 * M_PI * k / (n * dt);
  return M_PI / dt;
}

GateVerdict Verdict(const std::string& name, const std::string& measured, const std::string& limit,
                    GateVerdict::Kind kind, const std::string& why) {
  return {name, measured, limit, kind, why};
}

constexpr GateVerdict::Kind kPass = GateVerdict::Kind::kPass;
constexpr GateVerdict::Kind kWarn = GateVerdict::Kind::kWarn;
constexpr GateVerdict::Kind kRefuse = GateVerdict::Kind::kRefuse;

double Rmse(const nlohmann::json& entry) {
  return entry.is_object() && entry.contains("rmse_m") && entry["rmse_m"].is_number()
             ? entry["rmse_m"].get<double>()
             : std::nan("");
}

}  // namespace

identify::LogReadOptions LogReadOptionsOf(const PipelineOptions& a) { return a.log.read; }

bool Refuses(const std::vector<GateVerdict>& verdicts) {
  return std::any_of(verdicts.begin(), verdicts.end(),
                     [](const GateVerdict& v) { return v.kind == kRefuse; });
}

DataSupport MeasureDataSupport(const PipelineOptions& a) {
  DataSupport d;
  d.nyquist_rad_per_s = d.excitation_rad_per_s = std::numeric_limits<double>::infinity();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const identify::StageLog& log : ReadLogs(a)) {
    const double dt = log.MedianInterval_s();
    if (!(dt > 0)) continue;
    d.nyquist_rad_per_s = std::min(d.nyquist_rad_per_s, M_PI / dt);
    d.excitation_rad_per_s = std::min(d.excitation_rad_per_s, PowerBand(log.u_V, dt, 0.99));
    for (double u : log.u_V) lo = std::min(lo, u), hi = std::max(hi, u);
  }
  d.input_range_V = hi > lo ? hi - lo : 0.0;
  if (hi > lo) d.input_min_V = lo, d.input_max_V = hi;
  return d;
}

FitNoise FitNoiseOf(const nlohmann::json& fit) {
  const double top_of_band =
      fit.value("diagnostics", nlohmann::json::object()).value("noise_m", 0.0);
  FitNoise n;
  for (const auto& log : fit.value("logs", nlohmann::json::array())) {
    const nlohmann::json model = log.value("noise_model", nlohmann::json::object());
    const double rms = model.is_object() ? model.value("rms_m", 0.0) : 0.0;
    if (!(rms > n.rms_m)) continue;
    n.rms_m = rms;
    n.description = Fmt(rms * 1e9) + " nm RMS, the noise model of " +
                    log.value("file", std::string("the log")) + " (equivalent noise bandwidth " +
                    Fmt(model.value("bandwidth_Hz", 0.0)) + " Hz), taken as white";
  }
  // A residual with structure beyond its noise model holds model error, which the sensor does
  // not add to the measurement: then only the top of the band speaks for the sensor.
  const nlohmann::json misfit = fit.value("misfit", nlohmann::json::object());
  const bool fired = misfit.is_object() && misfit.value("fired", false);
  if (n.rms_m > 0 && !fired) return n;
  if (top_of_band > 0)
    n = {top_of_band,
         Fmt(top_of_band * 1e9) + " nm RMS, the fit's noise estimate from the top of the band" +
             (n.rms_m > 0 ? " (the residual's " + Fmt(n.rms_m * 1e9) +
                                " nm over the whole band holds model error: identify's misfit "
                                "test fired)"
                          : std::string())};
  return n;
}

DeployedLoop AnalyseDeployed(const PipelineOptions& a, const std::string& gains_file,
                             const std::string& scenario, double sensor_noise_m, double tf_s,
                             double drive_range_V) {
  const GainsFile g = ReadGainsFile(gains_file);
  LoopSpec<double> base;
  base.plant = g.plant;
  base.model = g.has_observer_model ? g.observer_model : g.plant;
  base.controller = g.controller;
  base.gains = g.gains;
  TargetArgs t;
  t.target = a.target;
  t.ts_s = a.ts_s;
  t.computation_delay = a.computation_delay;
  t.ros_distro = a.ros_distro;
  t.tf_s = tf_s;
  t.sensor_noise_m = sensor_noise_m;
  t.sensor_seed = 2;  // not tuning's: the check must not be of the sequence tuned on
  t.initial_state = a.loop_initial_state;
  tune::PidObjectiveOptions objective;
  objective.index = ParseIndexKind(a.index);
  tune::Scenario s;
  s.spec = scenario;
  objective.scenarios = {s};
  const auto problem = BuildTargetProblem(t, base, objective, tune::DefaultGainBounds());
  DeployedLoop d;
  d.drive_range_V = drive_range_V;
  const SampledDataResult run = problem->Run(g.gains, 0);
  d.trace = run.trace;
  const Trace& tr = d.trace;
  if (tr.t_s.empty()) return d;
  const double target_m = base.model.d_m_per_V * ParseSignalSpec(scenario)->Value(s.t_end_s);
  d.arrival_s = ArrivalTime(tr.t_s, tr.x_m, target_m);
  d.arrived = run.status == IntegrationStatus::kSuccess && d.arrival_s < 0.9 * s.t_end_s;
  d.ringing = MeasureRinging(tr.t_s, tr.u_V, d.arrival_s);
  d.chatter_V = tune::LateChatter_V(tr, target_m, s.t_end_s);
  d.overshoot_pct =
      100.0 * (*std::max_element(tr.x_m.begin(), tr.x_m.end()) - target_m) / std::abs(target_m);
  const auto& c = base.controller;
  size_t at_limit = 0;
  for (size_t i = 1; i < tr.u_V.size(); ++i)
    at_limit += c.Saturates() && (tr.u_V[i] >= c.u_max_V - 1e-9 || tr.u_V[i] <= c.u_min_V + 1e-9);
  d.saturated_fraction = tr.u_V.size() > 1 ? double(at_limit) / (tr.u_V.size() - 1) : 0.0;
  const tune::OperatingPoint point{tr.h_m.back(), tr.hhat_m.back(), tr.u_V.back()};
  // The frequency response without the noise (its seed does not matter to a linearisation).
  t.sensor_noise_m = 0.0;
  const auto quiet = BuildTargetProblem(t, base, objective, tune::DefaultGainBounds());
  d.sampled = quiet->SampledMargins(g.gains, point, &d.sampled_branches, 1.0);
  // The continuous design, with the deployed law's derivative filter (like with like).
  LoopSpec<double> spec = base;
  const double tf = TargetDerivativeFilter(t, g.gains, base.model.d_m_per_V);
  spec.controller.derivative_filter_s = tf > 0 ? tf : a.ts_s;
  spec.reference = ParseSignalSpec(scenario);
  d.spec = PrepareLoopSpec(spec);
  const auto plant = HysteresisCoefficients<double>::FromStage(d.spec.plant);
  const auto model = HysteresisCoefficients<double>::FromStage(d.spec.model);
  for (const double sign : {1.0, -1.0}) {
    const tune::LinearLoop loop =
        tune::LineariseLoop(d.spec, PlantHysteresisSlope(d.spec.plant, plant, point.h_m, sign),
                            HysteresisSlope(model, point.hhat_m, sign));
    tune::LoopMargins m = tune::ComputeMargins(loop);
    m.branch = sign > 0 ? "rising" : "falling";
    d.continuous = sign > 0 ? m : tune::Worse(d.continuous, m);
    d.continuous_branches.push_back(loop);
  }
  return d;
}

std::vector<GateVerdict> FitGates(const PipelineOptions& a, const nlohmann::json& fit) {
  std::vector<GateVerdict> v;
  StageParams p;
  try {
    // The pipeline's own fresh fit: what can fail here is the fitted values, not the file.
    p = StageFromJson(fit, "fit.json");
  } catch (const InputError& e) {
    // A family the loops do not carry (the even term or creep fitted, e.g. picked by
    // --fit-model auto) is a different remedy from a stage fitted outside its valid region.
    const bool family_not_carried = fit.value("model", "") == "pi" && fit.contains("parameters") &&
                                    !PlayTermTheLoopsDoNotCarry(fit["parameters"]).empty();
    v.push_back(Verdict(
        "fitted stage", e.what(), "a stage the loop can run (docs/model.md)", kRefuse,
        family_not_carried
            ? "the fitted family has terms the controller's loops do not carry: rerun with "
              "--fit-model pi or --fit-model piezo-stage (the families tune and export take)"
            : "the fit ended outside the stage's valid region (e.g. with the hysteresis "
              "switched off, beta + gamma <= 0): no model to tune on; read the fit's "
              "warnings, and try --multistart 10 or a log with hysteresis loops"));
    return v;
  }
  const auto unit_warnings = identify::ImplausibleUnitWarnings(p, ReadLogs(a));
  for (const std::string& w : unit_warnings)
    v.push_back(Verdict("units", w, "a plausible piezo stage", kRefuse,
                        "a model fitted in the wrong units is meaningless for control; give the "
                        "units (--time-unit, --output-unit, --input-unit) and rerun"));
  if (unit_warnings.empty())
    v.push_back(Verdict("units", "sample rate, natural frequency, d and stroke plausible",
                        "a plausible piezo stage", kPass, ""));
  // Explaining the log: against the static line x = g u + offset on every log it has.
  const nlohmann::json& linear = fit.value("linear_baseline", nlohmann::json::object());
  for (const char* key : {"logs", "validation"}) {
    if (!fit.contains(key) || !linear.contains(key)) continue;
    for (size_t i = 0; i < fit[key].size() && i < linear[key].size(); ++i) {
      const double model = Rmse(fit[key][i]), line = Rmse(linear[key][i]);
      if (!(std::isfinite(model) && std::isfinite(line))) continue;
      const std::string file = fit[key][i].value("file", std::string("?"));
      const bool worse = model > line;
      v.push_back(Verdict(
          "fit explains the log",
          std::string(key == std::string("logs") ? "fitted" : "validation") + " `" + file +
              "`: RMSE " + Fmt(model * 1e9, "%.4g") + " nm, the static line " +
              Fmt(line * 1e9, "%.4g") + " nm",
          "better than the static line", worse ? kRefuse : kPass,
          worse ? "the hysteresis model explains the log worse than a straight line: a local "
                  "minimum or the wrong model; try --multistart 10 or check the columns"
                : ""));
    }
  }
  const nlohmann::json& diag = fit.value("diagnostics", nlohmann::json::object());
  const double ratio = diag.value("rmse_over_noise", std::nan(""));
  // identify's own test (docs/identify.md): residual structure beyond its noise model, which
  // scales with the data, where the fit has one; else the older RMSE / noise ratio.
  const nlohmann::json& misfit = fit.value("misfit", nlohmann::json());
  if (misfit.is_object() && misfit.contains("fired")) {
    const bool fired = misfit.value("fired", false);
    v.push_back(Verdict(
        "fit leaves only noise",
        fired ? "residual structure beyond the noise model (identify's misfit test)"
              : "no residual structure beyond the noise model (identify's misfit test)",
        "no structure at level " + Fmt(misfit.value("level", 0.0), "%.3g"), fired ? kWarn : kPass,
        fired ? "the residual holds more than noise (model error or creep): the parameters carry "
                "no intervals and the controller rests on a model that is only approximately "
                "right; its margins are the guard"
              : ""));
  } else if (std::isfinite(ratio))
    v.push_back(Verdict("fit leaves only noise", "RMSE " + Fmt(ratio) + " x the noise estimate",
                        "<= 1.1", ratio > 1.1 ? kWarn : kPass,
                        ratio > 1.1
                            ? "the residual holds more than noise (model error or creep): the "
                              "parameters carry no intervals and the controller rests on a model "
                              "that is only approximately right; its margins are the guard"
                            : ""));
  return v;
}

std::vector<GateVerdict> LoopGates(const PipelineOptions& a, const DeployedLoop& d,
                                   const DataSupport& data, double max_crossover) {
  std::vector<GateVerdict> v;
  v.push_back(Verdict(
      "arrival",
      d.arrived ? "arrives (2 % band) at " + Fmt(d.arrival_s * 1e3) + " ms"
                : "never settles within 2 %, saturated " + Fmt(100 * d.saturated_fraction, "%.3g") +
                      " % of the time",
      "arrives before 90 % of the horizon", d.arrived ? kPass : kRefuse,
      d.arrived ? ""
                : "the loop does not reach the reference (amplifier saturated, or too slow): "
                  "check --u-limit against the scenario, or the units"));
  const double limit_V = a.max_ringing_pct / 100.0 * d.drive_range_V;
  const bool rings = d.chatter_V > limit_V;
  v.push_back(Verdict("ringing under the sensor noise",
                      Fmt(d.chatter_V) + " V peak to peak once settled (" +
                          Fmt(100 * d.chatter_V / d.drive_range_V) + " % of the drive range; " +
                          Fmt(d.ringing.peak_to_peak_V) + " V from the arrival on)",
                      "<= " + Fmt(a.max_ringing_pct) + " % (" + Fmt(limit_V) + " V, --max-ringing)",
                      rings ? kRefuse : kPass,
                      rings ? "the command chatters under the sensor noise: a slower loop or a "
                              "larger derivative filter (--tf) is needed"
                            : ""));
  const tune::LoopMargins& m = d.sampled;
  const auto& c = d.spec.controller;
  const tune::SampledLoopResponse& r = d.sampled_branches.front();
  if (c.Saturates() && (r.u_max_V >= c.u_max_V - 1e-9 || r.u_min_V <= c.u_min_V + 1e-9)) {
    v.push_back(Verdict("deployed loop linear at the end of the step",
                        "the command sits at the amplifier limit there", "within the limits",
                        kRefuse,
                        "the loop is open at its operating point: no margins can hold it"));
    return v;
  }
  v.push_back(Verdict("deployed loop stable",
                      m.closed_loop_stable ? "stable (winding number 0)" : "UNSTABLE", "stable",
                      m.closed_loop_stable ? kPass : kRefuse,
                      m.closed_loop_stable ? "" : "the sampled-data loop is unstable"));
  const bool pm_ok = m.phase_margin_deg >= a.min_phase_margin_deg - 1e-9;
  v.push_back(Verdict("phase margin (deployed)", Fmt(m.phase_margin_deg) + " deg",
                      ">= " + Fmt(a.min_phase_margin_deg) + " deg (--min-phase-margin)",
                      pm_ok ? kPass : kRefuse,
                      pm_ok ? "" : "the tuner could not meet the design constraint"));
  const bool ms_ok = m.sensitivity_peak <= a.max_sensitivity + 1e-9;
  v.push_back(Verdict("peak sensitivity Ms (deployed)", Fmt(m.sensitivity_peak),
                      "<= " + Fmt(a.max_sensitivity) + " (--max-sensitivity)",
                      ms_ok ? kPass : kRefuse,
                      ms_ok ? "" : "the tuner could not meet the design constraint"));
  const double wc = m.gain_crossover_rad_per_s;
  if (std::isfinite(wc)) {
    const bool beyond_nyquist = wc > data.nyquist_rad_per_s;
    const bool beyond_cap = wc > max_crossover * 1.05;
    const bool beyond_band = wc > data.excitation_rad_per_s;
    v.push_back(Verdict(
        "data support",
        "crossover " + Fmt(wc) + " rad/s; the log's Nyquist " + Fmt(data.nyquist_rad_per_s) +
            " rad/s, 99 % of its input power below " + Fmt(data.excitation_rad_per_s) + " rad/s",
        "crossover <= " + Fmt(max_crossover) + " rad/s (--max-crossover)",
        beyond_nyquist || beyond_cap ? kRefuse
        : beyond_band                ? kWarn
                                     : kPass,
        beyond_nyquist || beyond_cap
            ? "the loop is faster than the identification log can show the stage: its dynamics "
              "there are the model's guess; identify from a faster-sampled log"
        : beyond_band
            ? "the loop crosses over above the log's excitation: the model's dynamics there "
              "are extrapolated (a richer excitation, e.g. a chirp, would test them)"
            : ""));
  }
  return v;
}

GateVerdict VerificationGate(const PipelineOptions& a, const nlohmann::json& ver,
                             const nlohmann::json& tuned) {
  const bool stable = ver.value("stable", false);
  if (!stable)
    return Verdict("verification", "the exported law is UNSTABLE on the fitted stage", "stable",
                   kRefuse, "the file's own law diverges");
  const std::string index = ver.value("index", std::string("IAE"));
  const double verified =
      ver.contains("discrete") ? ver["discrete"].value(index, std::nan("")) : std::nan("");
  const double design =
      tuned.contains("indices") ? tuned["indices"].value(index, std::nan("")) : std::nan("");
  if (!(std::isfinite(verified) && std::isfinite(design) && design > 0))
    return Verdict("verification", "stable", "stable", kPass, "");
  const double change = 100.0 * (verified - design) / design;
  const bool degraded = change > a.max_degradation_pct;
  return Verdict("verification",
                 index + " " + Fmt(verified, "%.4g") + " under the " +
                     ver.value("target", std::string("pzt")) + " file's law against " +
                     Fmt(design, "%.4g") + " as tuned for it (" + Fmt(change, "%+.1f") + " %)",
                 "<= +" + Fmt(a.max_degradation_pct) + " %", degraded ? kRefuse : kPass,
                 degraded ? "the exported law does worse than the one tuned: retune with "
                            "--target set to this format"
                          : "");
}

}  // namespace pzt::cli

namespace pzt::cli {

nlohmann::json DeployedJson(const DeployedLoop& d, double window_s) {
  return {{"continuous", MarginsJson(d.continuous, {})},
          {"deployed", MarginsJson(d.sampled, {})},
          {"arrival_ms", d.arrival_s * 1e3},
          {"arrived", d.arrived},
          {"overshoot_pct", d.overshoot_pct},
          {"saturated_fraction", d.saturated_fraction},
          {"ringing_pp_V", d.ringing.peak_to_peak_V},
          {"chatter_pp_V", d.chatter_V},
          {"chatter_pct", 100.0 * d.chatter_V / d.drive_range_V},
          {"ringing_frequency_Hz", d.ringing.frequency_Hz},
          {"window_ms", window_s * 1e3}};
}

}  // namespace pzt::cli
