// pzt pipeline's report.md: what was fitted, tuned, exported and verified, in a minute's
// reading, with the commands that made it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "pipeline.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/io/table.hpp"
#include "pzt/tune/gains_file.hpp"

namespace pzt::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A record without the value (an older or hand-written file) shows "n/a", never "nan".
std::string Fmt(double v, const char* f = "%.4g") {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double Number(const json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

}  // namespace

namespace {

// Gains within 1 % of their range from a bound: the optimum lies on (or against) the bound, and
// a wider bound may do better.
std::vector<std::string> GainsOnBounds(const GainsFile& g) {
  std::vector<std::string> out;
  const json& t = g.tuning;
  if (!t.contains("constraints") || !t["constraints"].contains("bounds")) return out;
  const json& b = t["constraints"]["bounds"];
  const std::pair<const char*, double> gains[] = {
      {"Kp", g.gains.kp}, {"Ki", g.gains.ki}, {"Kd", g.gains.kd}};
  for (const auto& [name, v] : gains) {
    if (!b.contains(name) || !b[name].is_array() || b[name].size() != 2) continue;
    const double lo = b[name][0].get<double>(), hi = b[name][1].get<double>();
    const double tol = 0.01 * (hi - lo);
    if (v >= hi - tol)
      out.push_back(std::string(name) + " = " + Fmt(v, "%.4g") + " is at its upper bound " +
                    Fmt(hi, "%.4g"));
    if (v <= lo + tol)
      out.push_back(std::string(name) + " = " + Fmt(v, "%.4g") + " is at its lower bound " +
                    Fmt(lo, "%.4g") + (lo == 0.0 ? " (the term is switched off)" : ""));
  }
  return out;
}

}  // namespace

std::string PipelineReport(const PipelineOptions& a, const PipelineResult& result) {
  const fs::path dir(a.out_dir);
  const json fit = ReadJsonFile((dir / "fit.json").string());
  const json verification = fs::exists(dir / "verification.json")
                                ? ReadJsonFile((dir / "verification.json").string())
                                : json();
  std::ostringstream r;
  r << "# pzt report\n\n";
  r << "Stage log: `" << a.logs.front() << "`";
  if (!a.validate.empty()) r << ", validated on `" << a.validate.front() << "`";
  r << ".\n\n## Verdict\n\n";
  size_t warned = 0;
  for (const GateVerdict& v : result.verdicts) warned += v.kind == GateVerdict::Kind::kWarn;
  if (result.refused) {
    r << "**REFUSED: no controller file was written.** ";
    for (const GateVerdict& v : result.verdicts)
      if (v.kind == GateVerdict::Kind::kRefuse)
        r << "The " << v.name << " check failed: " << v.measured << " (limit: " << v.limit << "). "
          << v.why << ". ";
    r << "\n\n";
  } else {
    r << "**Passed every refusing check** (" << result.verdicts.size() << " checks, " << warned
      << " warning" << (warned == 1 ? "" : "s") << "); the controller files are in section 4.\n\n";
  }
  if (warned || !result.fit_warnings.empty()) {
    r << "Read before deploying:\n\n";
    for (const GateVerdict& v : result.verdicts)
      if (v.kind == GateVerdict::Kind::kWarn)
        r << "- **" << v.name << "**: " << v.measured << ". " << v.why << ".\n";
    for (const std::string& w : result.fit_warnings) r << "- the fit: " << w << "\n";
    r << "\n";
  }
  for (const std::string& n : result.notes) r << "- " << n << "\n";
  if (!result.notes.empty()) r << "\n";
  r << "| check | measured | limit | verdict |\n|---|---|---|---|\n";
  for (const GateVerdict& v : result.verdicts)
    r << "| " << v.name << " | " << v.measured << " | " << v.limit << " | "
      << (v.kind == GateVerdict::Kind::kPass   ? "pass"
          : v.kind == GateVerdict::Kind::kWarn ? "**warn**"
                                               : "**REFUSE**")
      << " |\n";
  r << "\n## 1. The fitted stage\n\n";
  if (fit.contains("parameters")) {
    r << "| parameter | value | std. error |\n|---|---|---|\n";
    for (auto it = fit["parameters"].begin(); it != fit["parameters"].end(); ++it) {
      const double se =
          fit.contains("std_error") ? Number(fit["std_error"], it.key()) : std::nan("");
      const double v = it.value().get<double>();
      const bool free =
          fit.contains("free") && fit["free"].is_array() &&
          std::find(fit["free"].begin(), fit["free"].end(), it.key()) != fit["free"].end();
      r << "| " << it.key() << " | " << Fmt(v, "%.6g") << " | "
        << (std::isfinite(se)
                ? Fmt(se, "%.3g") + (se > std::abs(v) ? " (not resolved by this log)" : "")
            : !free                                  ? "fixed"
            : fit.value("intervals_withheld", false) ? "withheld (the fit does not explain the log)"
                                                     : "none (rank-deficient fit)")
        << " |\n";
    }
  }
  auto fit_rows = [&](const char* key, const char* label) {
    if (!fit.contains(key)) return;
    for (const auto& l : fit[key])
      r << "- " << label << " `" << l.value("file", std::string("?")) << "`: RMSE "
        << Fmt(Number(l, "rmse_m") * 1e6, "%.4g") << " um, fit "
        << Fmt(Number(l, "fit_percent"), "%.2f") << " %\n";
  };
  r << "\n";
  fit_rows("logs", "fitted on");
  fit_rows("validation", "validated on");
  r << "\n";
  std::vector<std::string> plots;
  if (fs::exists(fs::path(a.out_dir) / "identify"))
    for (const auto& e : fs::directory_iterator(fs::path(a.out_dir) / "identify"))
      if (e.path().extension() == ".png") plots.push_back(e.path().filename().string());
  std::sort(plots.begin(), plots.end());
  for (const auto& p : plots) r << "![" << p << "](identify/" << p << ")\n\n";
  const auto how = [&] {
    r << "\n## How this was made\n\nEach step is a pzt command you can run yourself (the "
      << "whole run: `pzt pipeline --recipe " << (dir / "recipe.yaml").string()
      << " --out NEW_DIR`):\n\n";
    for (const auto& s : result.steps)
      r << "1. " << s.title << ":\n\n       " << s.command << "\n\n";
    return r.str();
  };
  const fs::path gains_path =
      result.gains_file.empty() ? dir / "gains.json" : fs::path(result.gains_file);
  if (!fs::exists(gains_path)) return how();
  const GainsFile gains_file = ReadGainsFile(gains_path.string());
  const json& gains = gains_file.tuning;
  r << "## 2. The tuned controller\n\n";
  if (gains_file.target.is_object())
    r << "Tuned for the " << gains_file.target.value("format", std::string("?"))
      << " law at Ts = " << Fmt(gains_file.target.value("sample_time_s", 0.0))
      << " s (the continuous stage under that discrete law, zero-order hold, from the "
      << (gains_file.initial_state == "rest" ? "stage at rest at 0 V" : "first command")
      << "), the sensor noise "
      << Fmt(gains_file.target.contains("sensor")
                 ? gains_file.target["sensor"].value("noise_rms_m", 0.0) * 1e9
                 : 0.0)
      << " nm RMS in every run.\n\n";
  r << "Tuner `" << gains.value("tuner", a.tuner) << "`, index " << gains.value("index", a.index)
    << ", cost " << Fmt(Number(gains, "cost"), "%.6g") << " after "
    << gains.value("evaluations", 0L) << " evaluations ("
    << gains.value("termination", std::string("?")) << ").\n\n";
  const json run = gains.value("target_run", json::object());
  r << "| Kp [V/V] | Ki [1/s] | Kd [s] | Tf [s] |\n|---|---|---|---|\n| "
    << Fmt(gains_file.gains.kp, "%.6g") << " | " << Fmt(gains_file.gains.ki, "%.6g") << " | "
    << Fmt(gains_file.gains.kd, "%.6g") << " | " << Fmt(Number(run, "derivative_filter_s"), "%.3g")
    << " |\n\n";
  for (const auto& b : GainsOnBounds(gains_file))
    r << "**" << b << "**: the optimum presses against the bound.\n\n";
  r << "Design constraints (of the deployed loop; docs/export.md#pzt-pipeline):\n\n"
    << "| constraint | limit |\n|---|---|\n"
    << "| phase margin | >= " << Fmt(a.min_phase_margin_deg) << " deg |\n"
    << "| peak sensitivity Ms | <= " << Fmt(a.max_sensitivity) << " |\n"
    << "| gain crossover | <= " << Fmt(Number(gains_file.target, "max_crossover_rad_per_s"))
    << " rad/s |\n"
    << "| command p-p after arrival (tuning) | <= "
    << Fmt(Number(gains_file.target, "max_peak_to_peak_V")) << " V |\n"
    << "| overshoot | "
    << (std::isfinite(a.max_overshoot_pct) ? "<= " + Fmt(a.max_overshoot_pct) + " %" : "none")
    << " |\n";
  if (gains.contains("constraints") && gains["constraints"].contains("u_limit_V") &&
      gains["constraints"]["u_limit_V"].is_array())
    r << "| amplifier | " << Fmt(gains["constraints"]["u_limit_V"][0].get<double>()) << " .. "
      << Fmt(gains["constraints"]["u_limit_V"][1].get<double>()) << " V ("
      << gains["constraints"].value("anti_windup", std::string("?")) << ") |\n";
  r << "\n";
  const json& dep = result.deployed;
  if (dep.is_object()) {
    r << "## 3. The deployed loop\n\n"
      << "Linearised at the step's final state (hysteresis as its local slope, the worse of the "
      << "rising and the falling branch). *Deployed*: the " << a.target
      << " law at Ts = " << Fmt(a.ts_s) << " s with its zero-order hold"
      << (a.computation_delay ? " and one sample of computation delay" : "")
      << " (the discrete loop on the unit circle); *continuous*: the design with the same "
      << "gains and Tf.\n\n"
      << "| | gain margin [dB] | phase margin [deg] | Ms | crossover [rad/s] | bandwidth [rad/s] | "
         "stable |\n|---|---|---|---|---|---|---|\n";
    for (const char* k : {"continuous", "deployed"}) {
      const json& m = dep[k];
      r << "| " << k << " | "
        << (m["gain_margin_dB"].is_null() ? std::string("inf") : Fmt(Number(m, "gain_margin_dB")))
        << " | " << Fmt(Number(m, "phase_margin_deg")) << " | "
        << Fmt(Number(m, "sensitivity_peak_Ms")) << " | "
        << Fmt(Number(m, "gain_crossover_rad_per_s")) << " | "
        << Fmt(Number(m, "bandwidth_rad_per_s")) << " | "
        << (m.value("closed_loop_stable", false) ? "yes" : "**no**") << " |\n";
    }
    r << "\n![Bode](bode.png)\n\n![Nyquist](nyquist.png)\n\n";
    r << "Deployed under the sensor noise: arrives (2 % band) at " << Fmt(Number(dep, "arrival_ms"))
      << " ms, overshoot " << Fmt(Number(dep, "overshoot_pct")) << " %, the command after arrival "
      << Fmt(Number(dep, "ringing_pp_V"))
      << " V peak to peak, once settled (the second half of the horizon) "
      << Fmt(Number(dep, "chatter_pp_V")) << " V (" << Fmt(Number(dep, "chatter_pct"))
      << " % of the drive range). The plot, step_response.csv (continuous design) and "
      << "deployed.csv cover " << Fmt(Number(dep, "window_ms")) << " ms.\n\n"
      << "![step response](step_response.png)\n\n";
  }
  r << "## 4. The exported controller\n\n";
  if (result.exported.empty()) r << "None (refused).\n";
  for (const auto& f : result.exported) r << "- `" << f << "`\n";
  const std::string verified =
      verification.is_object() ? verification.value("target", std::string("pzt")) : std::string();
  // pzt's law is the json, yaml, matlab and c-header files' law.
  const std::string tuned_for = gains_file.target.is_object()
                                    ? gains_file.target.value("format", std::string())
                                    : std::string();
  const bool tuned_for_verified =
      tuned_for == verified ||
      (tuned_for == "pzt" && (verified == "json" || verified == "yaml" || verified == "matlab" ||
                              verified == "c-header"));
  if (verification.is_object() && !result.exported.empty()) {
    const std::string index = verification.value("index", std::string("IAE"));
    const double continuous = Number(verification["continuous"], index);
    r << "\nVerification of the " << verified
      << " file's own law at Ts = " << Fmt(Number(verification, "sample_time_s")) << " s: " << index
      << " " << Fmt(Number(verification["discrete"], index), "%.5g")
      << (tuned_for_verified
              ? " against " + Fmt(Number(run.value("indices", json::object()), index), "%.5g") +
                    " as tuned for this law (under the sensor noise)"
              : " against " + Fmt(continuous, "%.5g") + " of the continuous design")
      << "; " << (verification.value("stable", false) ? "stable" : "UNSTABLE") << ".";
    if (tuned_for_verified)
      r << " The continuous design with the same gains gives " << Fmt(continuous, "%.5g")
        << "; the gains were designed for the sampled law, so the difference is no loss.";
    r << "\n";
    const json& u = verification["applied_voltage_V"];
    if (u.is_array() && u.size() == 2)
      r << "\nApplied voltage " << Fmt(u[0].get<double>()) << " to " << Fmt(u[1].get<double>())
        << " V without sensor noise.\n";
    if (verification.contains("not_carried") && !verification["not_carried"].empty()) {
      r << "\nThe " << verified << " file cannot carry:\n\n";
      for (const auto& n : verification["not_carried"]) r << "- " << n.get<std::string>() << "\n";
    }
    std::vector<std::string> warnings;
    for (const auto& w : verification.value("warnings", json::array())) {
      const std::string text = w.get<std::string>();
      // Measured against the continuous design, which these gains were not designed for.
      if (tuned_for_verified && text.find("retune") != std::string::npos) continue;
      warnings.push_back(text);
    }
    if (!warnings.empty()) {
      r << "\nWarnings of the verification:\n\n";
      for (const auto& w : warnings) r << "- " << w << "\n";
    }
  }
  return how();
}

}  // namespace pzt::cli
