// pzt pipeline's report.md: what was fitted, tuned, exported and verified, in a minute's
// reading, with the commands that made it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "pipeline.hpp"
#include "plot.hpp"
#include "pzt/core/json_io.hpp"
#include "pzt/core/table.hpp"
#include "pzt/export/gains_file.hpp"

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

void WriteStepPlot(const std::string& csv, const std::string& png) {
  const Table t = ReadTable(csv);
  const int tc = FindColumn(t, "t_s"), xc = FindColumn(t, "x_m"), uc = FindColumn(t, "u_V");
  Series x{"x", {}, {}}, u{"u applied", {}, {}};
  for (size_t i = 0; i < t.rows() && t.columns[tc][i] <= 0.02; ++i) {
    x.x.push_back(t.columns[tc][i] * 1e3);
    x.y.push_back(t.columns[xc][i] * 1e6);
    u.x.push_back(t.columns[tc][i] * 1e3);
    u.y.push_back(t.columns[uc][i]);
  }
  WritePng(png, {{"Tuned hybrid loop on the fitted stage: step response", "t [ms]", "x [um]", {x}},
                 {"Applied voltage", "t [ms]", "u [V]", {u}}});
}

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
  const GainsFile gains_file = ReadGainsFile((dir / "gains.json").string());
  const json verification = fs::exists(dir / "verification.json")
                                ? ReadJsonFile((dir / "verification.json").string())
                                : json();
  std::ostringstream r;
  r << "# pzt report\n\n";
  r << "Stage log: `" << a.logs.front() << "`";
  if (!a.validate.empty()) r << ", validated on `" << a.validate.front() << "`";
  r << ".\n\n## 1. The fitted stage\n\n";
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
  const json& gains = gains_file.tuning;
  r << "## 2. The tuned controller\n\n";
  if (gains_file.target.is_object())
    r << "Tuned for the " << gains_file.target.value("format", std::string("?"))
      << " law at Ts = " << Fmt(gains_file.target.value("sample_time_s", 0.0))
      << " s (the continuous stage under that discrete law, zero-order hold, from the "
      << (gains_file.initial_state == "rest" ? "stage at rest at 0 V" : "first command")
      << ").\n\n";
  r << "Tuner `" << gains.value("tuner", a.tuner) << "`, index " << gains.value("index", a.index)
    << ", cost " << Fmt(Number(gains, "cost"), "%.6g") << " after "
    << gains.value("evaluations", 0L) << " evaluations ("
    << gains.value("termination", std::string("?")) << ").\n\n";
  r << "| Kp [V/V] | Ki [1/s] | Kd [s] |\n|---|---|---|\n| " << Fmt(gains_file.gains.kp, "%.6g")
    << " | " << Fmt(gains_file.gains.ki, "%.6g") << " | " << Fmt(gains_file.gains.kd, "%.6g")
    << " |\n\n";
  for (const auto& b : GainsOnBounds(gains_file))
    r << "**" << b << "**: the optimum presses against the bound; widen --bounds to see "
      << "whether it moves.\n\n";
  if (gains.contains("step_metrics") && gains["step_metrics"].is_object()) {
    const json& s = gains["step_metrics"];
    r << "Step response: rise time " << Fmt(Number(s, "rise_time_ms")) << " ms, overshoot "
      << Fmt(Number(s, "overshoot_pct")) << " %, settling time "
      << Fmt(Number(s, "settling_time_ms")) << " ms.\n\n";
  }
  if (gains.contains("margins") && gains["margins"].is_object()) {
    const json& m = gains["margins"];
    const bool no_phase_crossing = !m.contains("gain_margin_dB") || m["gain_margin_dB"].is_null();
    r << "Margins of the loop linearised at its final state (hysteresis as its local slope, the "
      << "worse of the rising and the falling branch): gain margin "
      << (no_phase_crossing ? std::string("infinite (the phase never reaches -180 deg)")
                            : Fmt(Number(m, "gain_margin_dB")) + " dB")
      << ", phase margin " << Fmt(Number(m, "phase_margin_deg")) << " deg, peak sensitivity Ms "
      << Fmt(Number(m, "sensitivity_peak_Ms")) << ", closed-loop bandwidth "
      << Fmt(Number(m, "bandwidth_rad_per_s")) << " rad/s"
      << (m.value("saturated", false) ? "; the amplifier is saturated there" : "")
      << (m.value("closed_loop_stable", true) ? "" : "; the linearised closed loop is UNSTABLE")
      << ".\n\n";
  }
  if (gains.contains("constraints"))
    r << "Constraints: `" << gains["constraints"].dump() << "`\n\n";
  r << "![step response](step_response.png)\n\n";
  r << "## 3. The exported controller\n\n";
  for (const auto& f : result.exported) r << "- `" << f << "`\n";
  if (!verification.is_null()) {
    r << "\nVerification at Ts = " << Fmt(Number(verification, "sample_time_s"))
      << " s: " << verification.value("index", std::string("IAE")) << " "
      << Fmt(Number(verification["continuous"], verification.value("index", std::string("IAE"))),
             "%.5g")
      << " (continuous) against "
      << Fmt(Number(verification["discrete"], verification.value("index", std::string("IAE"))),
             "%.5g")
      << " (the " << verification.value("target", std::string("pzt")) << " law, zero-order hold"
      << (verification.value("initial_state", std::string()) == "rest"
              ? ", the stage at rest at 0 V before the first command"
              : "")
      << "), a change of " << Fmt(Number(verification, "degradation_pct"), "%.1f") << " %";
    if (verification.value("initial_state", std::string()) == "rest")
      r << " (sampling alone: " << Fmt(Number(verification, "sampling_degradation_pct"), "%.1f")
        << " %)";
    r << "; " << (verification.value("stable", false) ? "stable" : "UNSTABLE") << ".";
    if (verification.contains("suggested_sample_time_s"))
      r << " **More than 10 % lost: Ts = " << Fmt(Number(verification, "suggested_sample_time_s"))
        << " s holds the design** (or retune for the target: --target).";
    r << "\n";
    const json& u = verification["applied_voltage_V"];
    if (u.is_array() && u.size() == 2)
      r << "\nApplied voltage " << Fmt(u[0].get<double>()) << " to " << Fmt(u[1].get<double>())
        << " V";
    const json& ring = verification["ringing_after_arrival"]["discrete"];
    if (ring.is_object())
      r << "; after arrival it varies by " << Fmt(Number(ring, "total_variation_V"))
        << " V in total (" << Fmt(Number(ring, "peak_to_peak_V")) << " V peak to peak, RMS du/dt "
        << Fmt(Number(ring, "du_rms_V_per_s")) << " V/s)";
    r << ".\n";
    if (verification.contains("not_carried") && !verification["not_carried"].empty()) {
      r << "\nThe " << verification.value("target", std::string("pzt"))
        << " file cannot carry:\n\n";
      for (const auto& n : verification["not_carried"]) r << "- " << n.get<std::string>() << "\n";
    }
    if (verification.contains("warnings") && !verification["warnings"].empty()) {
      r << "\nWarnings of the verification:\n\n";
      for (const auto& w : verification["warnings"]) r << "- " << w.get<std::string>() << "\n";
    }
  }
  r << "\n## How this was made\n\nEach step is a pzt command you can run yourself:\n\n";
  for (const auto& s : result.steps) r << "1. " << s.title << ":\n\n       " << s.command << "\n\n";
  return r.str();
}

}  // namespace pzt::cli
